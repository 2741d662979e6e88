baustelle_module(planner
  DEPS baustelle::core baustelle::plan baustelle::assembly baustelle::motion baustelle::komo baustelle::logic baustelle::stability baustelle::site baustelle::design
       baustelle::robot nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)
