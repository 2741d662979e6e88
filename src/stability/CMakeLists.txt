# Stability costs (psi_neighbors, psi_statics) and the rigid-block equilibrium LP (COIN-OR CLP).
# GLPK is only the tests' second LP solver.
baustelle_module(stability
                 DEPS baustelle::design PkgConfig::CLP Eigen3::Eigen fmt::fmt
                      nlohmann_json::nlohmann_json
                 TEST_DEPS glpk)

# Temporary until bench/CMakeLists.txt globs bench/*_bench.cpp (then delete this block).
if(BAUSTELLE_BUILD_BENCH AND NOT TARGET stability_bench
   AND NOT EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_executable(stability_bench ${PROJECT_SOURCE_DIR}/bench/stability_bench.cpp)
  target_link_libraries(stability_bench PRIVATE baustelle::stability benchmark::benchmark_main)
endif()
