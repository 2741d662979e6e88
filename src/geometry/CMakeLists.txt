baustelle_module(geometry DEPS Eigen3::Eigen Qhull::qhull_r fmt::fmt TEST_DEPS PkgConfig::BULLET)
