#include "planner/options.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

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
          {"insertion_slices", o.bound.komo.insertion_slices}};
}

namespace {

template <typename T>
void read(const nlohmann::json& j, const char* key, T& value, const std::string& file) {
  const auto it = j.find(key);
  if (it == j.end()) return;
  try {
    value = it->get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(file, fmt::format("options.{}", key),
                     fmt::format("wrong type ({})", it->type_name()));
  }
}

}  // namespace

PlannerOptions optionsFromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw InputError(file, "options", "not an object");
  PlannerOptions o;
  std::string psi = std::string(toString(o.psi));
  read(j, "psi", psi, file);
  const std::optional<PsiKind> kind = parsePsiKind(psi);
  if (!kind) throw InputError(file, "options.psi", fmt::format("unknown psi '{}'", psi));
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
  read(j, "insertion_slices", o.bound.komo.insertion_slices, file);
  try {
    validate(o);
  } catch (const InputError& e) {
    throw InputError(file, "options", e.what());
  }
  return o;
}

void validate(const PlannerOptions& o) {
  auto bad = [](const char* flag, auto value, const char* problem) {
    throw InputError(flag, fmt::format("{}", value), problem);
  };
  if (o.n_max < 1 || o.n_max > 8) bad("--n-max", o.n_max, "must be between 1 and 8");
  if (o.max_expansions < 1) bad("--expansions", o.max_expansions, "must be at least 1");
  if (o.min_candidates < 1) bad("--min-candidates", o.min_candidates, "must be at least 1");
  if (!(o.epsilon >= 0)) bad("--epsilon", o.epsilon, "must be >= 0");
  if (o.max_candidates < 1) bad("--max-candidates", o.max_candidates, "must be at least 1");
  if (!(o.part_scale > 0 && o.part_scale <= 1))
    bad("--part-scale", o.part_scale, "must be in (0, 1]");
  if (o.bound.komo.slices_per_phase < 2)
    bad("--n-t", o.bound.komo.slices_per_phase, "must be >= 2");
  if (!(o.bound.komo.phase_duration > 0))
    bad("--phase-duration", o.bound.komo.phase_duration, "must be > 0");
  if (o.bound.max_restarts < 0) bad("--max-restarts", o.bound.max_restarts, "must be >= 0");
  if (!(o.bound.t_max_pose > 0)) bad("--t-max-pose", o.bound.t_max_pose, "must be > 0");
  if (!(o.bound.t_max_seq > 0)) bad("--t-max-seq", o.bound.t_max_seq, "must be > 0");
  if (!(o.bound.t_max_full > 0)) bad("--t-max-full", o.bound.t_max_full, "must be > 0");
  if (o.rrt.max_iterations < 1) bad("--rrt-iterations", o.rrt.max_iterations, "must be >= 1");
  if (o.rrt_retry_iterations < 1)
    bad("--rrt-retry-iterations", o.rrt_retry_iterations, "must be >= 1");
  if (o.retry_restarts < 0) bad("--retry-restarts", o.retry_restarts, "must be >= 0");
  if (!(o.rrt.resolution > 0)) bad("--rrt-resolution", o.rrt.resolution, "must be > 0");
  const komo::KomoOptions& k = o.bound.komo;
  for (const auto& [flag, v] : {std::pair{"--robot-margin", k.robot_margin},
                                {"--placing-margin", k.placing_margin},
                                {"--gripper-margin", k.gripper_margin},
                                {"--part-margin", k.part_margin}})
    if (!(v >= 0 && v <= 1)) bad(flag, v, "must be in [0, 1] m");
  if (!(k.contact_tolerance >= 0 && k.contact_tolerance <= 0.01))
    bad("--contact-tolerance", k.contact_tolerance, "must be in [0, 0.01] m");
  if (!(k.insertion_distance >= 0 && k.insertion_distance <= 2))
    bad("--insertion-distance", k.insertion_distance, "must be in [0, 2] m");
  if (k.insertion_slices < 2 || k.insertion_slices >= k.slices_per_phase)
    bad("--insertion-slices", k.insertion_slices, "must be at least 2 and less than --n-t");
}

}  // namespace baustelle::planner
