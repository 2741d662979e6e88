cmake_minimum_required(VERSION 3.25)
project(baustelle VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BAUSTELLE_WERROR "Treat warnings as errors" ON)
option(BAUSTELLE_BUILD_TESTS "Build the unit tests" ON)
option(BAUSTELLE_BUILD_BENCH "Build the benchmarks" ON)
option(BAUSTELLE_BUILD_CLI "Build the baustelle CLI and its end-to-end tests" ON)
option(BAUSTELLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BAUSTELLE_FUZZ "Build the libFuzzer harnesses (clang; the fuzz preset, fuzz/README.md)" OFF)

add_compile_options(-Wall -Wextra)
if(BAUSTELLE_WERROR)
  add_compile_options(-Werror)
endif()
if(BAUSTELLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BAUSTELLE_FUZZ)
  # Coverage for libFuzzer in every library; each harness links the fuzzer's main (fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()

include(cmake/Dependencies.cmake)
include(cmake/PrecompiledHeaders.cmake)
include(cmake/BaustelleModule.cmake)

if(BAUSTELLE_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Modules in dependency order (STYLE.md): each depends only on those before it and declares
# every module it includes from. The CLI and the
# benchmarks link every one of them.
set(BAUSTELLE_MODULES core geometry design assembly robot plan site collision stability logic optim komo motion
                      planner verify report)
foreach(module ${BAUSTELLE_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()
if(BAUSTELLE_BUILD_CLI)
  add_subdirectory(src/cli)
endif()
add_subdirectory(fuzz)

if(BAUSTELLE_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(BAUSTELLE_BUILD_TESTS AND BAUSTELLE_BUILD_CLI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
