# End-to-end tests of the CLI: each tests/cli/*.sh runs the built `baustelle` binary and checks
# its outputs and exit codes. Label "e2e" (the ASan preset runs only "unit").
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${cli_tests})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:baustelle> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS "e2e" TIMEOUT 600)
endforeach()
