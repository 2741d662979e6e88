# Robot models: URDF loading (urdfdom), forward kinematics and Jacobians. InputError comes from the
# header-only design/error.hpp, so this module does not link baustelle::design.
# bench/robot_bench.cpp is built by bench/CMakeLists.txt.
baustelle_module(robot DEPS baustelle::geometry urdfdom::urdfdom_model fmt::fmt)
