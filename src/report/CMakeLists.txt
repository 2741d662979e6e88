# Reports of designs and runs. For now: the design picture (SVG, plan + oblique view).
baustelle_module(report DEPS baustelle::design fmt::fmt)

# Temporary until bench/CMakeLists.txt globs bench/*_bench.cpp (then delete this block).
if(BAUSTELLE_BUILD_BENCH AND NOT TARGET design_bench
   AND NOT EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_executable(design_bench ${PROJECT_SOURCE_DIR}/bench/design_bench.cpp)
  target_link_libraries(design_bench PRIVATE baustelle::report benchmark::benchmark_main)
endif()
