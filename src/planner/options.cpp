#include "planner/options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <type_traits>

#include "core/error.hpp"
#include "core/limits.hpp"

namespace baustelle::planner {

komo::BoundOptions PlannerOptions::defaultBoundOptions() {
  komo::BoundOptions o;
  // Counted restarts keep a run reproducible on a loaded machine; 8 random base positions find
  // a P_pose/P_seq solution for every reachable pavilion part in bench/komo_bench.cpp.
  o.max_restarts = 8;
  o.t_max_pose = 20.0;
  o.t_max_seq = 30.0;
  o.t_max_full = 60.0;
  return o;
}

int PlannerOptions::defaultThreads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

std::optional<StabilityMode> parseStabilityMode(std::string_view name) {
  if (name == "certify") return StabilityMode::kCertify;
  if (name == "rank") return StabilityMode::kRank;
  return std::nullopt;
}

std::string_view toString(StabilityMode mode) {
  return mode == StabilityMode::kCertify ? "certify" : "rank";
}

EquilibriumOptions connectionOptions(const PlannerOptions& o, const Design& design) {
  EquilibriumOptions eq = connectionDefaults(design);
  if (o.mu >= 0) eq.mu = o.mu;
  if (o.bolt_tension >= 0) eq.bolt_tension = o.bolt_tension;
  if (o.ground_bolt_tension >= 0) eq.ground_bolt_tension = o.ground_bolt_tension;
  return eq;
}

nlohmann::json toJson(const PlannerOptions& o) {
  return {{"psi", std::string(toString(o.psi))},
          {"n_max", o.n_max},
          {"expansions", o.max_expansions},
          {"min_candidates", o.min_candidates},
          {"epsilon", o.epsilon},
          {"max_candidates", o.max_candidates},
          {"rrt", o.use_rrt},
          {"part_scale", o.part_scale},
          {"n_t", o.bound.komo.slices_per_phase},
          {"phase_duration", o.bound.komo.phase_duration},
          {"max_restarts", o.bound.max_restarts},
          {"t_max_pose", o.bound.t_max_pose},
          {"t_max_seq", o.bound.t_max_seq},
          {"t_max_full", o.bound.t_max_full},
          {"rrt_iterations", o.rrt.max_iterations},
          {"rrt_retry_iterations", o.rrt_retry_iterations},
          {"retry_restarts", o.retry_restarts},
          {"rrt_resolution", o.rrt.resolution},
          {"robot_margin", o.bound.komo.robot_margin},
          {"placing_margin", o.bound.komo.placing_margin},
          {"gripper_margin", o.bound.komo.gripper_margin},
          {"part_margin", o.bound.komo.part_margin},
          {"contact_tolerance", o.bound.komo.contact_tolerance},
          {"insertion_distance", o.bound.komo.insertion_distance},
          {"max_insertion_distance", o.bound.komo.max_insertion_distance},
          {"insertion_slices", o.bound.komo.insertion_slices},
          {"min_insertion_up", o.min_insertion_up},
          {"min_insertion_angle", o.min_insertion_angle},
          {"stability", std::string(toString(o.stability))},
          {"mu", o.mu},
          {"bolt_tension", o.bolt_tension},
          {"ground_bolt_tension", o.ground_bolt_tension},
          {"prop_capacity", o.props.capacity},
          {"prop_max_length", o.props.max_length},
          {"prop_radius", o.props.radius},
          {"prop_event_seconds", o.props.event_seconds}};
}

namespace {

template <typename T>
void read(const nlohmann::json& j, const char* key, T& value, const std::string& file) {
  const auto it = j.find(key);
  if (it == j.end()) return;
  const auto wrong = [&](const char* expected) {
    throw InputError(file, fmt::format("/options/{}", key),
                     fmt::format("expected {}, got {}", expected, it->type_name()));
  };
  // Each JSON type only where the option has it: nlohmann would turn 2.5 into 2 and 1e300 into
  // whatever the cast gives.
  if constexpr (std::is_same_v<T, bool>) {
    if (!it->is_boolean()) wrong("true or false");
    value = it->get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!it->is_number_integer()) wrong("an integer");
    bool fits;
    if (it->is_number_unsigned()) {
      fits = it->get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    } else {
      const std::int64_t v = it->get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>)
        fits = v >= 0 && static_cast<std::uint64_t>(v) <=
                             static_cast<std::uint64_t>(std::numeric_limits<T>::max());
      else
        fits = v >= static_cast<std::int64_t>(std::numeric_limits<T>::lowest()) &&
               v <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
    }
    if (!fits)
      throw InputError(file, fmt::format("/options/{}", key),
                       fmt::format("{} is out of range", it->dump()));
    value = it->get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!it->is_number()) wrong("a number");
    value = it->get<T>();
  } else {
    if (!it->is_string()) wrong("a string");
    value = it->get<T>();
  }
}

}  // namespace

PlannerOptions optionsFromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw InputError(file, "/options", "not an object");
  PlannerOptions o;
  std::string psi = std::string(toString(o.psi));
  read(j, "psi", psi, file);
  const std::optional<PsiKind> kind = parsePsiKind(psi);
  if (!kind) throw InputError(file, "/options/psi", fmt::format("unknown psi '{}'", psi));
  o.psi = *kind;
  read(j, "n_max", o.n_max, file);
  read(j, "expansions", o.max_expansions, file);
  read(j, "min_candidates", o.min_candidates, file);
  read(j, "epsilon", o.epsilon, file);
  read(j, "max_candidates", o.max_candidates, file);
  read(j, "rrt", o.use_rrt, file);
  read(j, "part_scale", o.part_scale, file);
  read(j, "n_t", o.bound.komo.slices_per_phase, file);
  read(j, "phase_duration", o.bound.komo.phase_duration, file);
  read(j, "max_restarts", o.bound.max_restarts, file);
  read(j, "t_max_pose", o.bound.t_max_pose, file);
  read(j, "t_max_seq", o.bound.t_max_seq, file);
  read(j, "t_max_full", o.bound.t_max_full, file);
  read(j, "rrt_iterations", o.rrt.max_iterations, file);
  read(j, "rrt_retry_iterations", o.rrt_retry_iterations, file);
  read(j, "retry_restarts", o.retry_restarts, file);
  read(j, "rrt_resolution", o.rrt.resolution, file);
  read(j, "robot_margin", o.bound.komo.robot_margin, file);
  read(j, "placing_margin", o.bound.komo.placing_margin, file);
  read(j, "gripper_margin", o.bound.komo.gripper_margin, file);
  read(j, "part_margin", o.bound.komo.part_margin, file);
  read(j, "contact_tolerance", o.bound.komo.contact_tolerance, file);
  read(j, "insertion_distance", o.bound.komo.insertion_distance, file);
  read(j, "max_insertion_distance", o.bound.komo.max_insertion_distance, file);
  read(j, "insertion_slices", o.bound.komo.insertion_slices, file);
  read(j, "min_insertion_up", o.min_insertion_up, file);
  read(j, "min_insertion_angle", o.min_insertion_angle, file);
  std::string mode = "rank";  // a plan from before certification
  read(j, "stability", mode, file);
  const std::optional<StabilityMode> stability = parseStabilityMode(mode);
  if (!stability)
    throw InputError(file, "/options/stability", fmt::format("unknown stability '{}'", mode));
  o.stability = *stability;
  read(j, "mu", o.mu, file);
  read(j, "bolt_tension", o.bolt_tension, file);
  read(j, "ground_bolt_tension", o.ground_bolt_tension, file);
  read(j, "prop_capacity", o.props.capacity, file);
  read(j, "prop_max_length", o.props.max_length, file);
  read(j, "prop_radius", o.props.radius, file);
  read(j, "prop_event_seconds", o.props.event_seconds, file);
  try {
    validate(o);
  } catch (const InputError& e) {
    throw InputError(file, "/options", e.what());
  }
  return o;
}

void validate(const PlannerOptions& o) {
  auto bad = [](const char* flag, auto value, const char* problem) {
    throw InputError(flag, fmt::format("{}", value), problem);
  };
  // Upper bounds keep a run's memory and time finite (n_t = 100000 took 1.7 GB in 10 s); each
  // is far above what the planner needs (the defaults are 1, 200000, 4, 6, 2000, 10000, 64,
  // 20, 4 s and 8). The margins and tolerances (defaults 0.1, 0.02, 0, 0.1 and 0.001 m,
  // insertion 0.15 m in 4 slices) are bounded where they still mean something.
  if (o.n_max < 1 || o.n_max > 8) bad("--n-max", o.n_max, "must be between 1 and 8");
  if (o.threads < 1 || o.threads > 256) bad("--threads", o.threads, "must be between 1 and 256");
  if (o.max_expansions < 1 || o.max_expansions > 10'000'000)
    bad("--expansions", o.max_expansions, "must be between 1 and 10000000");
  if (o.min_candidates < 1 || o.min_candidates > 100'000)
    bad("--min-candidates", o.min_candidates, "must be between 1 and 100000");
  if (!(o.epsilon >= 0 && o.epsilon <= 1e6))
    bad("--epsilon", o.epsilon, "must be between 0 and 1e6");
  if (o.max_candidates < 1 || o.max_candidates > 100'000)
    bad("--max-candidates", o.max_candidates, "must be between 1 and 100000");
  if (!(o.part_scale >= limits::kMinPartScale && o.part_scale <= 1))
    bad("--part-scale", o.part_scale, "must be in [0.1, 1]");
  if (!(o.min_insertion_up >= 0 && o.min_insertion_up <= 1))
    bad("--min-insertion-up", o.min_insertion_up, "must be in [0, 1]");
  if (!(o.min_insertion_angle >= 0 && o.min_insertion_angle <= 45))
    bad("--min-insertion-angle", o.min_insertion_angle, "must be in [0, 45] degrees");
  // Negative connections mean "the design's default"; otherwise bounded like `stability`'s.
  if (!(o.mu <= 10) || std::isnan(o.mu)) bad("--mu", o.mu, "must be at most 10");
  if (!(o.bolt_tension <= 1e9) || std::isnan(o.bolt_tension))
    bad("--bolt-tension", o.bolt_tension, "must be at most 1e9 N");
  if (!(o.ground_bolt_tension <= 1e9) || std::isnan(o.ground_bolt_tension))
    bad("--ground-bolt-tension", o.ground_bolt_tension, "must be at most 1e9 N");
  if (!(o.props.capacity > 0 && o.props.capacity <= 1e9))
    bad("--prop-capacity", o.props.capacity, "must be in (0, 1e9] N");
  if (!(o.props.max_length > 0 && o.props.max_length <= 1000))
    bad("--prop-max-length", o.props.max_length, "must be in (0, 1000] m");
  if (!(o.props.radius > 0 && o.props.radius <= 10))
    bad("--prop-radius", o.props.radius, "must be in (0, 10] m");
  if (!(o.props.event_seconds >= 0 && o.props.event_seconds <= 1e6))
    bad("--prop-event-seconds", o.props.event_seconds, "must be in [0, 1e6] s");
  if (o.bound.komo.slices_per_phase < 2 || o.bound.komo.slices_per_phase > 500)
    bad("--n-t", o.bound.komo.slices_per_phase, "must be between 2 and 500");
  if (!(o.bound.komo.phase_duration > 0 && o.bound.komo.phase_duration <= 1e4))
    bad("--phase-duration", o.bound.komo.phase_duration, "must be in (0, 10000] s");
  if (o.bound.max_restarts < 0 || o.bound.max_restarts > 100'000)
    bad("--max-restarts", o.bound.max_restarts, "must be between 0 and 100000");
  if (!(o.bound.t_max_pose > 0 && o.bound.t_max_pose <= 86400))
    bad("--t-max-pose", o.bound.t_max_pose, "must be in (0, 86400] s");
  if (!(o.bound.t_max_seq > 0 && o.bound.t_max_seq <= 86400))
    bad("--t-max-seq", o.bound.t_max_seq, "must be in (0, 86400] s");
  if (!(o.bound.t_max_full > 0 && o.bound.t_max_full <= 86400))
    bad("--t-max-full", o.bound.t_max_full, "must be in (0, 86400] s");
  if (o.rrt.max_iterations < 1 || o.rrt.max_iterations > 10'000'000)
    bad("--rrt-iterations", o.rrt.max_iterations, "must be between 1 and 10000000");
  if (o.rrt_retry_iterations < 1 || o.rrt_retry_iterations > 10'000'000)
    bad("--rrt-retry-iterations", o.rrt_retry_iterations, "must be between 1 and 10000000");
  if (o.retry_restarts < 0 || o.retry_restarts > 100'000)
    bad("--retry-restarts", o.retry_restarts, "must be between 0 and 100000");
  if (!(o.rrt.resolution >= 1e-4 && o.rrt.resolution <= 1))
    bad("--rrt-resolution", o.rrt.resolution, "must be in [0.0001, 1] m");
  const komo::KomoOptions& k = o.bound.komo;
  for (const auto& [flag, v] : {std::pair{"--robot-margin", k.robot_margin},
                                {"--placing-margin", k.placing_margin},
                                {"--gripper-margin", k.gripper_margin},
                                {"--part-margin", k.part_margin}})
    if (!(v >= 0 && v <= 1)) bad(flag, v, "must be in [0, 1] m");
  if (!(k.contact_tolerance >= 0 && k.contact_tolerance <= limits::kMaxContactTolerance))
    bad("--contact-tolerance", k.contact_tolerance, "must be in [0, 0.01] m");
  if (!(k.insertion_distance >= 0 && k.insertion_distance <= 2))
    bad("--insertion-distance", k.insertion_distance, "must be in [0, 2] m");
  if (!(k.max_insertion_distance >= 0 && k.max_insertion_distance <= 2))
    bad("--max-insertion-distance", k.max_insertion_distance, "must be in [0, 2] m");
  if (k.insertion_slices < 2 || k.insertion_slices >= k.slices_per_phase)
    bad("--insertion-slices", k.insertion_slices, "must be at least 2 and less than --n-t");
}

}  // namespace baustelle::planner
