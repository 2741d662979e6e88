# Reports of designs and runs: the design picture (SVG, plan + oblique view), the run figures
# (SVG charts, the reference table) and the HTML report with the 3-D viewer (docs/report.md).
baustelle_module(report DEPS baustelle::core baustelle::plan baustelle::design baustelle::geometry baustelle::stability nlohmann_json::nlohmann_json
                             fmt::fmt)

# The viewer (viewer/, TypeScript + three.js) is bundled at build time by scripts/build-viewer.sh
# into <build>/viewer/index.html; `baustelle report` reads that file at run time (no node then).
# Needs node and npm at build time only; without node the target is skipped and `baustelle
# report` says how to build it.
find_program(BAUSTELLE_NODE node)
option(BAUSTELLE_BUILD_VIEWER "Bundle the report viewer (needs node and npm at build time)" ON)
set(viewer_out ${CMAKE_BINARY_DIR}/viewer/index.html)
if(BAUSTELLE_BUILD_VIEWER AND BAUSTELLE_NODE)
  file(GLOB viewer_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/viewer/src/*.ts)
  add_custom_command(
    OUTPUT ${viewer_out}
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-viewer.sh ${CMAKE_BINARY_DIR}/viewer
    DEPENDS ${viewer_sources} ${PROJECT_SOURCE_DIR}/viewer/index.html
            ${PROJECT_SOURCE_DIR}/viewer/package-lock.json
            ${PROJECT_SOURCE_DIR}/scripts/build-viewer.sh
    COMMENT "Bundling the report viewer (scripts/build-viewer.sh)"
    VERBATIM)
  add_custom_target(viewer ALL DEPENDS ${viewer_out})
endif()
target_compile_definitions(baustelle_report PRIVATE BAUSTELLE_VIEWER_FILE="${viewer_out}")
