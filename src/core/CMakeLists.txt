# The bottom of the module graph: input errors, reading files, atomic writes, hashing, a stopwatch.
# Every other module links it (directly or through the modules it uses).
baustelle_module(core DEPS fmt::fmt)
