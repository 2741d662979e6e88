# Fuzzing (fuzz/README.md). In the fuzz preset (clang, BAUSTELLE_FUZZ): one libFuzzer harness per
# input format, fuzz_NAME. In every build with tests: fuzz_regression_test, which replays the
# seeds and the inputs that once crashed a harness through the same targets.
add_library(baustelle_fuzz_targets STATIC targets.cpp)
target_include_directories(baustelle_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(baustelle_fuzz_targets PUBLIC baustelle::design baustelle::robot
                                                    baustelle::logic baustelle::plan)

if(BAUSTELLE_FUZZ)
  foreach(name design_json obj compas urdf pddl plan)
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE BAUSTELLE_FUZZ_NAME="${name}")
    target_link_libraries(fuzz_${name} PRIVATE baustelle_fuzz_targets)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(BAUSTELLE_BUILD_TESTS)
  add_executable(fuzz_regression_test regression_test.cpp)
  target_link_libraries(fuzz_regression_test PRIVATE baustelle_fuzz_targets GTest::gtest
                                                     GTest::gtest_main)
  target_compile_definitions(fuzz_regression_test
                             PRIVATE BAUSTELLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  baustelle_add_gtest(fuzz_regression_test)
endif()
