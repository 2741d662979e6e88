# The plan file (docs/plan-format.md) as a typed document: one reader, one writer, the schema
# version. The planner writes it; the verifier, the report and the exports read it.
baustelle_module(plan DEPS baustelle::core baustelle::geometry baustelle::design baustelle::robot
                          nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)
