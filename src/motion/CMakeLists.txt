# Sampling-based motion bound P_RRT (DESIGN.md 4, item 5): OMPL RRT-Connect between the switch
# configurations of P_seq, shortcutting, and a final P_full smoothing.
baustelle_module(motion DEPS baustelle::core baustelle::komo baustelle_ompl fmt::fmt nlohmann_json::nlohmann_json TEST_COST 6)
