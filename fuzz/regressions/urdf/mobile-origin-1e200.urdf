<?xml version="1.0"?>
<!--
  Baustelle mobile manipulator, 6 DoF (DESIGN.md section 1). Metres and radians.

  Frame of the robot: mobile_origin is a world-aligned frame on the ground; its world pose X_WB
  is chosen by the site layout (src/site, the footprint's centre), which also narrows the base
  x, y limits per design. Joint vector q, in this order:
    q0 mobile_x           prismatic along +x of mobile_origin (site bounds; +-60 m here)
    q1 mobile_y           prismatic along +y
    q2 mobile_yaw         continuous about +z (rad; no wrap in FK)
    q3 mobile_lift        prismatic along +z: height of the arm pivot above the ground
    q4 mobile_arm_pitch   revolute, 0 = arm horizontal, positive raises it (lower limit 0: the arm
                          never bends below its joint)
    q5 mobile_wrist_roll  revolute about the arm's axis
  Tool frame: mobile_gripper, at the gripper's tip on the arm axis, 3.8 m from the pivot.
  Reach of mobile_gripper: height 0.1 m (lift low, arm level; the arm then clears the ground by
  2 cm) to 6.5 + 3.8 sin(1.45) = 10.27 m; horizontally 0.45 + 3.8 cos(pitch) from the yaw axis.

  Collision geometry: base box, mast, arm, gripper.
  Mast trick: the lift is a telescopic mast, whose length URDF cannot make follow q3. The mast is
  one capsule fixed to the moving pivot, reaching 6.5 m (the full lift range) down from it. Above
  the ground it is exact for every lift value; the surplus below z = 0 lies under the base, so it
  can meet only the ground and the base box: mast and base may touch the ground
  (<disable_ground_collision>); mast and base are adjacent and never checked against each other.

  <capsule radius length> is a Baustelle extension (as in SDFormat): length is the distance
  between the two sphere centres along the capsule's z axis.
-->
<robot name="mobile">
  <link name="mobile_origin"/>

  <joint name="mobile_x" type="prismatic">
    <parent link="mobile_origin"/>
    <child link="mobile_carriage_x"/>
    <axis xyz="1 0 0"/>
    <limit lower="-60.0" upper="60.0" effort="1e4" velocity="1.0"/>
  </joint>
  <link name="mobile_carriage_x"/>

  <joint name="mobile_y" type="prismatic">
    <parent link="mobile_carriage_x"/>
    <child link="mobile_carriage_y"/>
    <axis xyz="0 1 0"/>
    <limit lower="-60.0" upper="60.0" effort="1e4" velocity="1.0"/>
  </joint>
  <link name="mobile_carriage_y"/>

  <joint name="mobile_yaw" type="continuous">
    <parent link="mobile_carriage_y"/>
    <child link="mobile_base"/>
    <axis xyz="0 0 1"/>
    <limit effort="1e4" velocity="1.0"/>
  </joint>

  <!-- Base: 1.2 x 0.8 m, 0.3 m high, its frame on the ground at the yaw axis. -->
  <link name="mobile_base">
    <visual name="base">
      <origin xyz="0 0 0.15"/>
      <geometry><box size="1.2 0.8 0.3"/></geometry>
    </visual>
    <collision name="base">
      <origin xyz="0 0 0.15"/>
      <geometry><box size="1.2 0.8 0.3"/></geometry>
    </collision>
  </link>

  <!-- The mast stands at the base's front edge so the arm can go down to 0.1 m. -->
  <joint name="mobile_lift" type="prismatic">
    <parent link="mobile_base"/>
    <child link="mobile_mast"/>
    <origin xyz="1e200 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.1" upper="6.5" effort="1e4" velocity="0.5"/>
  </joint>

  <link name="mobile_mast">
    <visual name="mast">
      <origin xyz="0 0 -3.25"/>
      <geometry><cylinder radius="0.12" length="6.5"/></geometry>
    </visual>
    <collision name="mast">
      <origin xyz="0 0 -3.25"/>
      <geometry><capsule radius="0.12" length="6.5"/></geometry>
    </collision>
  </link>

  <!-- Axis -y: a positive angle lifts the arm's tip (+x) upward. -->
  <joint name="mobile_arm_pitch" type="revolute">
    <parent link="mobile_mast"/>
    <child link="mobile_arm"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="1.45" effort="1e4" velocity="0.5"/>
  </joint>

  <!-- Arm: 0.2..3.5 m along x from the pivot, 0.16 m square. -->
  <link name="mobile_arm">
    <visual name="arm">
      <origin xyz="1.85 0 0"/>
      <geometry><box size="3.3 0.16 0.16"/></geometry>
    </visual>
    <collision name="arm">
      <origin xyz="1.85 0 0"/>
      <geometry><box size="3.3 0.16 0.16"/></geometry>
    </collision>
  </link>

  <joint name="mobile_wrist_roll" type="revolute">
    <parent link="mobile_arm"/>
    <child link="mobile_wrist"/>
    <origin xyz="3.5 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1e3" velocity="1.0"/>
  </joint>

  <!-- Gripper: 0..0.3 m beyond the wrist. -->
  <link name="mobile_wrist">
    <visual name="gripper">
      <origin xyz="0.15 0 0"/>
      <geometry><box size="0.3 0.24 0.12"/></geometry>
    </visual>
    <collision name="gripper">
      <origin xyz="0.15 0 0"/>
      <geometry><box size="0.3 0.24 0.12"/></geometry>
    </collision>
  </link>

  <joint name="mobile_tool" type="fixed">
    <parent link="mobile_wrist"/>
    <child link="mobile_gripper"/>
    <origin xyz="0.3 0 0"/>
  </joint>
  <link name="mobile_gripper"/>

  <disable_ground_collision link="mobile_base"/>
  <disable_ground_collision link="mobile_mast"/>
</robot>
