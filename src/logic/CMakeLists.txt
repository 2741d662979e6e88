# Symbolic planning: PDDL parser, grounding, search primitives (DESIGN.md section 2 and 5).
# Depends on baustelle::design only for the header-only design/error.hpp (InputError), which the
# module's include path (src/) already reaches, so nothing is linked.
baustelle_module(logic)

# Temporary benchmark target until bench/CMakeLists.txt exists (the lead's glob then builds
# bench/logic_bench.cpp as bin/logic_bench and this block steps aside).
if(BAUSTELLE_BUILD_BENCH AND NOT EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_executable(logic_bench ${PROJECT_SOURCE_DIR}/bench/logic_bench.cpp)
  target_link_libraries(logic_bench PRIVATE baustelle::logic benchmark::benchmark_main)
  target_compile_definitions(logic_bench PRIVATE BAUSTELLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
