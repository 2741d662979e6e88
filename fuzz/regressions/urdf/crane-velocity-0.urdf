<?xml version="1.0"?>
<!--
  Baustelle tower crane, 6 DoF (DESIGN.md section 1). Metres and radians.

  Frame of the robot: crane_base sits on the ground (z = 0) at the foot of the mast; its world
  pose X_WB is chosen by the site layout (src/site). Joint vector q, in this order:
    q0 crane_slew        continuous about +z, the jib direction (rad; no wrap in FK)
    q1 crane_trolley     prismatic along the jib: radial distance of the hook from the mast axis
    q2 crane_hoist       prismatic along +z: height of the hook block frame above the base
    q3 crane_hook_yaw    continuous about +z (hook swivel)
    q4 crane_hook_pitch  revolute about +y, +-0.2
    q5 crane_hook_roll   revolute about +x, +-0.2
  Tool frame: crane_hook, 0.3 m below the hook joints (where a part is attached).
  Reach of crane_hook (pitch = roll = 0): radius 3..50 m from the mast axis, height 0.0..13.7 m.

  Collision geometry: mast, jib (with counter-jib), trolley, hook block, cable, hook.
  Cable trick: URDF cannot express a link whose length follows the hoist, so the cable is one
  capsule fixed to the hook block, running upward from the block's top with the length of the
  longest cable (block at its lowest, 1.0 m, up to the trolley's underside, 15.45 m). Below the
  trolley it is therefore exact for every hoist value; when the hook is raised, the surplus sticks
  out above the jib (z > 15.45 m), where nothing but the crane's own jib and trolley can be, so
  cable-vs-jib and cable-vs-trolley are disabled below (<disable_collisions>, SRDF syntax; links
  joined directly or through shapeless frames, like cable and hook block, are never checked). The
  mast stands on the ground: <disable_ground_collision>.

  <capsule radius length> is a Baustelle extension (as in SDFormat): length is the distance
  between the two sphere centres along the capsule's z axis.
-->
<robot name="crane">
  <link name="crane_base">
    <visual name="mast">
      <origin xyz="0 0 8.0"/>
      <geometry><box size="1.6 1.6 16.0"/></geometry>
    </visual>
    <collision name="mast">
      <origin xyz="0 0 8.0"/>
      <geometry><box size="1.6 1.6 16.0"/></geometry>
    </collision>
  </link>

  <joint name="crane_slew" type="continuous">
    <parent link="crane_base"/>
    <child link="crane_jib"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1e7" velocity="0"/>
  </joint>

  <!-- Jib from -12 m (counter-jib) to +52 m along x, 16.0..17.6 m high. -->
  <link name="crane_jib">
    <visual name="jib">
      <origin xyz="20.0 0 16.8"/>
      <geometry><box size="64.0 1.4 1.6"/></geometry>
    </visual>
    <collision name="jib">
      <origin xyz="20.0 0 16.8"/>
      <geometry><box size="64.0 1.4 1.6"/></geometry>
    </collision>
  </link>

  <joint name="crane_trolley" type="prismatic">
    <parent link="crane_jib"/>
    <child link="crane_trolley"/>
    <origin xyz="0 0 15.7"/>
    <axis xyz="1 0 0"/>
    <limit lower="3.0" upper="50.0" effort="1e5" velocity="1.0"/>
  </joint>

  <!-- Trolley under the jib: 15.45..15.95 m high. -->
  <link name="crane_trolley">
    <visual name="trolley">
      <origin xyz="0 0 -0.05"/>
      <geometry><box size="1.2 1.2 0.5"/></geometry>
    </visual>
    <collision name="trolley">
      <origin xyz="0 0 -0.05"/>
      <geometry><box size="1.2 1.2 0.5"/></geometry>
    </collision>
  </link>

  <!-- The joint origin is at ground level below the trolley, so q2 is the block frame's height. -->
  <joint name="crane_hoist" type="prismatic">
    <parent link="crane_trolley"/>
    <child link="crane_hook_block"/>
    <origin xyz="0 0 -15.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.3" upper="14.0" effort="1e5" velocity="1.0"/>
  </joint>

  <!-- Hook block (sheaves), 0.1..0.7 m above the block frame. -->
  <link name="crane_hook_block">
    <visual name="hook_block">
      <origin xyz="0 0 0.4"/>
      <geometry><box size="0.6 0.6 0.6"/></geometry>
    </visual>
    <collision name="hook_block">
      <origin xyz="0 0 0.4"/>
      <geometry><box size="0.6 0.6 0.6"/></geometry>
    </collision>
  </link>

  <joint name="crane_cable_mount" type="fixed">
    <parent link="crane_hook_block"/>
    <child link="crane_cable"/>
    <origin xyz="0 0 0.7"/>
  </joint>

  <!-- Cable: segment from the block top up 14.45 m (see the cable trick above). -->
  <link name="crane_cable">
    <visual name="cable">
      <origin xyz="0 0 7.225"/>
      <geometry><cylinder radius="0.04" length="14.45"/></geometry>
    </visual>
    <collision name="cable">
      <origin xyz="0 0 7.225"/>
      <geometry><capsule radius="0.04" length="14.45"/></geometry>
    </collision>
  </link>

  <joint name="crane_hook_yaw" type="continuous">
    <parent link="crane_hook_block"/>
    <child link="crane_hook_swivel"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1e3" velocity="1.0"/>
  </joint>
  <link name="crane_hook_swivel"/>

  <joint name="crane_hook_pitch" type="revolute">
    <parent link="crane_hook_swivel"/>
    <child link="crane_hook_gimbal"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="1e3" velocity="0.5"/>
  </joint>
  <link name="crane_hook_gimbal"/>

  <joint name="crane_hook_roll" type="revolute">
    <parent link="crane_hook_gimbal"/>
    <child link="crane_hook_body"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="1e3" velocity="0.5"/>
  </joint>

  <!-- Hook, hanging 0..0.3 m below the hook joints. -->
  <link name="crane_hook_body">
    <visual name="hook">
      <origin xyz="0 0 -0.15"/>
      <geometry><box size="0.3 0.3 0.3"/></geometry>
    </visual>
    <collision name="hook">
      <origin xyz="0 0 -0.15"/>
      <geometry><box size="0.3 0.3 0.3"/></geometry>
    </collision>
  </link>

  <joint name="crane_hook_tool" type="fixed">
    <parent link="crane_hook_body"/>
    <child link="crane_hook"/>
    <origin xyz="0 0 -0.3"/>
  </joint>
  <link name="crane_hook"/>

  <disable_collisions link1="crane_cable" link2="crane_jib" reason="cable surplus above the jib"/>
  <disable_collisions link1="crane_cable" link2="crane_trolley" reason="the cable hangs from it"/>
  <disable_ground_collision link="crane_base"/>
</robot>
