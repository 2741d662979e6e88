# Stability costs (psi_neighbors, psi_statics) and the rigid-block equilibrium LP (COIN-OR CLP).
# GLPK is only the tests' second LP solver.
baustelle_module(stability
                 DEPS baustelle::design PkgConfig::CLP Eigen3::Eigen fmt::fmt Threads::Threads
                      nlohmann_json::nlohmann_json
                 TEST_DEPS glpk
                 TEST_COST 4)

