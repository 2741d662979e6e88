# Collision layer: static scene in a dynamic AABB tree, signed-distance pair queries (geometry's
# GJK/EPA). bench/collision_bench.cpp compares against Bullet and FCL (bench/CMakeLists.txt).
baustelle_module(collision DEPS baustelle::geometry fmt::fmt)
