# Robot models: URDF loading (urdfdom), forward kinematics and Jacobians. InputError comes from the
# header-only design/error.hpp, so this module does not link baustelle::design.
baustelle_module(robot DEPS baustelle::geometry urdfdom::urdfdom_model fmt::fmt)

# Temporary until bench/CMakeLists.txt exists (the lead's glob then builds bin/robot_bench).
if(BAUSTELLE_BUILD_BENCH AND NOT EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_executable(robot_bench ${PROJECT_SOURCE_DIR}/bench/robot_bench.cpp)
  target_link_libraries(robot_bench PRIVATE baustelle::robot benchmark::benchmark_main)
  target_compile_definitions(robot_bench PRIVATE BAUSTELLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
