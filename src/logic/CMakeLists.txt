# Symbolic planning: PDDL parser, grounding, search primitives (DESIGN.md section 2 and 5).
baustelle_module(logic DEPS baustelle::core)
