# Symbolic planning: PDDL parser, grounding, search primitives (DESIGN.md section 2 and 5).
# Depends on baustelle::design only for the header-only design/error.hpp (InputError), which the
# module's include path (src/) already reaches, so nothing is linked.
baustelle_module(logic)
