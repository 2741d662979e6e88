# Ipopt is the NLP cross-check (coinor-libipopt-dev, scripts/install-deps.sh).
if(NOT TARGET PkgConfig::IPOPT)
  message(FATAL_ERROR "optim: Ipopt not found via pkg-config (install coinor-libipopt-dev)")
endif()
baustelle_module(optim DEPS Eigen3::Eigen fmt::fmt PkgConfig::IPOPT TEST_COST 3)
