# The design model, its loaders/writers and finalizeDesign. OBJ is parsed by hand (io_obj.cpp)
# rather than with tinyobjloader so that every error can name its line.
baustelle_module(design DEPS baustelle::core baustelle::geometry nlohmann_json::nlohmann_json spdlog::spdlog
                 fmt::fmt
                 TEST_COST 4)
