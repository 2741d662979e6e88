# The independent plan verifier (baustelle verify) and the frames export (baustelle export):
# reads a plan file and re-checks it with its own kinematics and collision queries, never the
# planner's or komo's. komo is only a test dependency (it makes real trajectories for the tests).
baustelle_module(verify
                 DEPS baustelle::core baustelle::plan baustelle::stability baustelle::collision baustelle::robot baustelle::design
                      baustelle::geometry nlohmann_json::nlohmann_json fmt::fmt
                 TEST_DEPS baustelle::komo baustelle::site
                 TEST_COST 25)
# sweep.cpp and verify.cpp each define kInf and pairKey in an anonymous namespace: in one unity
# batch they would clash, so sweep.cpp compiles on its own.
set_source_files_properties(sweep.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
