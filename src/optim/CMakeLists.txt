# Ipopt is the NLP cross-check (coinor-libipopt-dev, scripts/install-deps.sh).
if(NOT TARGET PkgConfig::IPOPT)
  message(FATAL_ERROR "optim: Ipopt not found via pkg-config (install coinor-libipopt-dev)")
endif()
baustelle_module(optim DEPS Eigen3::Eigen fmt::fmt PkgConfig::IPOPT)

# Temporary until the lead wires bench/CMakeLists.txt (its glob will build bench/optim_bench.cpp
# too; remove this block then). CHOLMOD is linked only to compare factorisations.
if(BAUSTELLE_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/optim_bench.cpp
   AND NOT EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_library(BAUSTELLE_CHOLMOD_LIBRARY cholmod)
  add_executable(optim_bench ${PROJECT_SOURCE_DIR}/bench/optim_bench.cpp)
  target_link_libraries(optim_bench PRIVATE baustelle::optim benchmark::benchmark_main)
  if(BAUSTELLE_CHOLMOD_LIBRARY)
    target_include_directories(optim_bench SYSTEM PRIVATE /usr/include/suitesparse)
    target_link_libraries(optim_bench PRIVATE ${BAUSTELLE_CHOLMOD_LIBRARY})
    target_compile_definitions(optim_bench PRIVATE BAUSTELLE_HAVE_CHOLMOD=1)
  endif()
endif()
