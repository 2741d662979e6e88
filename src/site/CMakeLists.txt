# The construction site of a design: crane base, stock yard and stock poses, mobile robot start
# and base bounds, reach check.
baustelle_module(site DEPS baustelle::core baustelle::design baustelle::robot fmt::fmt)
