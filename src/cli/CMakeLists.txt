file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(baustelle ${cli_sources})
target_link_libraries(baustelle PRIVATE baustelle::geometry CLI11::CLI11 spdlog::spdlog fmt::fmt
                                        nlohmann_json::nlohmann_json)
