# Robot models: URDF loading (urdfdom), forward kinematics and Jacobians.
# bench/robot_bench.cpp is built by bench/CMakeLists.txt.
baustelle_module(robot DEPS baustelle::core baustelle::geometry urdfdom::urdfdom_model fmt::fmt)
