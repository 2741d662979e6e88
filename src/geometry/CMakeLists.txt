baustelle_module(geometry DEPS baustelle::core Eigen3::Eigen Qhull::qhull_r fmt::fmt TEST_DEPS PkgConfig::BULLET TEST_COST 3)
