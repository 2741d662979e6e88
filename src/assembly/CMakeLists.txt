# Assembly geometry: the directions along which a part can reach its target past the parts
# already built (insertion cones from the design's interfaces).
baustelle_module(assembly DEPS baustelle::core baustelle::geometry baustelle::design fmt::fmt)
