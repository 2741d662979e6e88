# baustelle_module(NAME DEPS <targets...> [TEST_DEPS <targets...>])
# Builds src/NAME/*.cpp into the library baustelle_NAME (alias baustelle::NAME) and
# src/NAME/test/*_test.cpp into one GoogleTest executable NAME_test registered with ctest.
function(baustelle_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;TEST_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(sources)
    add_library(baustelle_${name} STATIC ${sources})
    target_include_directories(baustelle_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(baustelle_${name} PUBLIC ${ARG_DEPS})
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
      gtest_discover_tests(${name}_test DISCOVERY_MODE PRE_TEST
                           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                           PROPERTIES LABELS unit)
    endif()
  endif()
endfunction()
