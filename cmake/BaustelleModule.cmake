# baustelle_module(NAME DEPS <targets...> [TEST_DEPS <targets...>] [TEST_SHARDS <n>]
#                  [TEST_COST <seconds>])
# Builds src/NAME/*.cpp into the library baustelle_NAME (alias baustelle::NAME) and
# src/NAME/test/*_test.cpp into one GoogleTest executable NAME_test registered with ctest
# (baustelle_add_gtest: one process per executable, or TEST_SHARDS processes that split its
# test cases; TEST_COST is about how many seconds the whole executable takes, for ctest's order).
function(baustelle_module name)
  cmake_parse_arguments(ARG "" "TEST_SHARDS;TEST_COST" "DEPS;TEST_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(sources)
    add_library(baustelle_${name} STATIC ${sources})
    target_include_directories(baustelle_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(baustelle_${name} PUBLIC ${ARG_DEPS})
    baustelle_use_pch(baustelle_${name})
  else()
    add_library(baustelle_${name} INTERFACE)
    target_include_directories(baustelle_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(baustelle_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(baustelle::${name} ALIAS baustelle_${name})

  if(BAUSTELLE_BUILD_TESTS)
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
    if(tests)
      add_executable(${name}_test ${tests})
      target_link_libraries(${name}_test PRIVATE baustelle::${name} ${ARG_TEST_DEPS} GTest::gtest GTest::gtest_main)
      target_compile_definitions(${name}_test PRIVATE BAUSTELLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      baustelle_use_pch(${name}_test TEST)
      # Unset SHARDS/COST get baustelle_add_gtest's defaults.
      baustelle_add_gtest(${name}_test SHARDS "${ARG_TEST_SHARDS}" COST "${ARG_TEST_COST}")
    endif()
  endif()
endfunction()

# baustelle_add_gtest(TARGET [SHARDS n] [COST seconds]): registers the GoogleTest executable
# TARGET with ctest as one test (label "unit"), or as n tests TARGET/1of<n> .. TARGET/<n>of<n>
# that each run every n-th test case (GoogleTest's GTEST_TOTAL_SHARDS/GTEST_SHARD_INDEX). One
# process per executable builds each shared fixture (the default pavilion, the verifier's plan)
# once; one process per test case (gtest_discover_tests) built them once per test case. Every
# test case of the executable runs, none is listed in CMake. ctest prints the output of a failed
# test: GoogleTest's [ RUN ] / [  FAILED  ] lines name the failing case, and the last [ RUN ]
# line names the one that crashed or hung. `TARGET --gtest_filter=Suite.Case` runs one case.
# ctest starts the costliest first (COST, then the times it measured in earlier runs), so that the
# long executables do not end up alone on one core at the end.
function(baustelle_add_gtest target)
  cmake_parse_arguments(ARG "" "SHARDS;COST" "" ${ARGN})
  if(NOT ARG_SHARDS)
    set(ARG_SHARDS 1)
  endif()
  if(NOT ARG_COST)
    set(ARG_COST 1)
  endif()
  math(EXPR last "${ARG_SHARDS} - 1")
  foreach(index RANGE ${last})
    if(ARG_SHARDS EQUAL 1)
      set(test_name ${target})
      set(env "")
    else()
      math(EXPR shard "${index} + 1")
      set(test_name ${target}/${shard}of${ARG_SHARDS})
      set(env "GTEST_TOTAL_SHARDS=${ARG_SHARDS};GTEST_SHARD_INDEX=${index}")
    endif()
    add_test(NAME ${test_name} COMMAND ${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    math(EXPR cost "${ARG_COST} / ${ARG_SHARDS} + 1")
    set_tests_properties(${test_name} PROPERTIES LABELS unit COST ${cost} TIMEOUT 1500)
    if(env)
      set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${env}")
    endif()
  endforeach()
endfunction()
