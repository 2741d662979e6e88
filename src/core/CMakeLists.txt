# The bottom of the module graph: input errors, reading files (with their limits), the JSON
# reader, input text checks, atomic writes, hashing, a stopwatch. Every other module links it
# (directly or through the modules it uses).
baustelle_module(core DEPS fmt::fmt nlohmann_json::nlohmann_json)
