# KOMO-style trajectory optimisation: the NLPs of a skeleton (features, objectives, modes) and
# the bounds P_pose, P_seq, P_full with stochastic restarts and an independent re-check.
baustelle_module(komo DEPS baustelle::core baustelle::plan baustelle::assembly baustelle::site baustelle::collision baustelle::optim baustelle::robot
                     baustelle::design baustelle::geometry nlohmann_json::nlohmann_json fmt::fmt
                 TEST_COST 30)
