# End-to-end tests of the CLI: each tests/cli/*.sh runs the built `baustelle` binary and checks
# its outputs and exit codes. Label "e2e" (the ASan preset runs only "unit").
# COST: about the seconds each takes in the release build, so that ctest starts the long ones
# (plan_cli is a minute of the release test phase) first, beside the unit tests, not last.
set(cli_test_cost_plan_cli 70)
set(cli_test_cost_plan_threads_cli 90)
set(cli_test_cost_hostile_cli 35)
set(cli_test_cost_report_cli 25)
set(cli_test_cost_verify_cli 5)
set(cli_test_cost_solve_cli 3)
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${cli_tests})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:baustelle> ${PROJECT_SOURCE_DIR})
  set(cost 1)
  if(DEFINED cli_test_cost_${name})
    set(cost ${cli_test_cost_${name}})
  endif()
  set_tests_properties(cli.${name} PROPERTIES LABELS "e2e" TIMEOUT 600 COST ${cost})
endforeach()

# The Python module against the CLI (tests/python, pytest): label e2e, beside the asan build.
if(BAUSTELLE_PYTHON)
  add_test(NAME python.pytest
           COMMAND ${BAUSTELLE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(
    python.pytest
    PROPERTIES LABELS "e2e" TIMEOUT 600 COST 30
               ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BAUSTELLE_CLI=$<TARGET_FILE:baustelle>")
endif()
