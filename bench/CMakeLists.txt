# Benchmarks: every bench/<name>_bench.cpp becomes bin/<name>_bench (Google Benchmark), linked
# against every Baustelle module. They are not part of the default build (`make build`, `make
# test`): the target `benchmarks` builds them all, and `make bench` builds and runs them
# (scripts/bench.sh).
add_custom_target(benchmarks)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
find_library(BAUSTELLE_CHOLMOD_LIBRARY cholmod)
set(bench_modules)
foreach(module ${BAUSTELLE_MODULES})
  if(TARGET baustelle_${module})
    list(APPEND bench_modules baustelle::${module})
  endif()
endforeach()
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${source})
  add_dependencies(benchmarks ${name})
  # Second opinions some benchmarks compare against: Bullet and FCL (collision), CHOLMOD (optim).
  target_link_libraries(${name} PRIVATE ${bench_modules} PkgConfig::BULLET fcl
                                        benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE BAUSTELLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  baustelle_use_pch(${name})
  if(BAUSTELLE_CHOLMOD_LIBRARY)
    target_include_directories(${name} SYSTEM PRIVATE /usr/include/suitesparse)
    target_link_libraries(${name} PRIVATE ${BAUSTELLE_CHOLMOD_LIBRARY})
    target_compile_definitions(${name} PRIVATE BAUSTELLE_HAVE_CHOLMOD=1)
  endif()
endforeach()
