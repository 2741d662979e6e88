#include "planner/plan_document.hpp"

#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"

namespace baustelle::planner {

namespace {

std::string vectorText(const Eigen::VectorXd& q) {
  return nlohmann::json(std::vector<double>(q.data(), q.data() + q.size())).dump();
}

void appendElement(std::string& chunk, const std::string& element) {
  if (!chunk.empty()) chunk += ',';
  chunk += element;
}

const nlohmann::json& need(const nlohmann::json& j, const char* key, const std::string& file,
                           const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(file, where, fmt::format("missing key '{}'", key));
  return *it;
}

Eigen::VectorXd toVector(const nlohmann::json& j, const std::string& file,
                         const std::string& where) {
  if (!j.is_array()) throw InputError(file, where, "expected an array of numbers");
  Eigen::VectorXd q(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw InputError(file, where, "expected an array of numbers");
    q[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  }
  return q;
}

}  // namespace

PlanDocument::PlanDocument(PlanHeader header) : header_(std::move(header)) {
  appendElement(t_, nlohmann::json(0.0).dump());
  appendElement(crane_, vectorText(header_.q_crane_start));
  appendElement(mobile_, vectorText(header_.q_mobile_start));
  last_crane_ = header_.q_crane_start;
  last_mobile_ = header_.q_mobile_start;
}

void PlanDocument::append(const SubgoalRecord& r) {
  if (r.t.size() != r.q_crane.size() || r.t.size() != r.q_mobile.size())
    throw std::invalid_argument("PlanDocument::append: samples of unequal length");
  subgoal_meta_.push_back(r.meta);
  appendElement(subgoals_, r.meta.dump());
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (!(r.t[i] > last_t_))
      throw std::invalid_argument("PlanDocument::append: time not increasing");
    last_t_ = r.t[i];
    appendElement(t_, nlohmann::json(r.t[i]).dump());
    appendElement(crane_, vectorText(r.q_crane[i]));
    appendElement(mobile_, vectorText(r.q_mobile[i]));
  }
  if (!r.t.empty()) {
    last_crane_ = r.q_crane.back();
    last_mobile_ = r.q_mobile.back();
  }
  for (const auto& g : r.grasps) appendElement(grasps_, g.dump());
  for (const auto& p : r.placements) {
    appendElement(placements_, p.dump());
    placed_ids_.push_back(p.at("part").get<std::string>());
  }
}

std::string PlanDocument::text(const PlanStatus& s) const {
  std::string out;
  out.reserve(t_.size() + crane_.size() + mobile_.size() + subgoals_.size() + grasps_.size() +
              placements_.size() + 65536);
  out += R"({"format":"baustelle-plan","version":1,"complete":)";
  out += s.complete ? "true" : "false";
  out += ",\"design\":" + header_.design.dump();
  out += ",\"robots\":" + header_.robots.dump();
  out += ",\"site\":" + header_.site.dump();
  out += ",\"options\":" + header_.options.dump();
  out += ",\"seed\":" + std::to_string(header_.seed);
  out += ",\"subgoals\":[" + subgoals_ + "]";
  out += ",\"trajectory\":{\"t\":[";
  out += t_;
  out += "],\"crane\":[";
  out += crane_;
  out += "],\"mobile\":[";
  out += mobile_;
  out += "]},\"grasps\":[";
  out += grasps_;
  out += "],\"placements\":[";
  out += placements_;
  out += "],\"unplaced\":" + s.unplaced.dump();
  out += ",\"planner_state\":" + s.planner_state.dump();
  out += ",\"statistics\":" + s.statistics.dump();
  out += "}\n";
  return out;
}

void PlanDocument::write(const std::string& path, const PlanStatus& status) const {
  writeFileAtomically(path, text(status));
}

PlanDocument PlanDocument::fromJson(const nlohmann::json& plan, const std::string& file) {
  if (!plan.is_object() || plan.value("format", "") != "baustelle-plan")
    throw InputError(file, "format", "not a baustelle plan file");
  if (plan.value("version", 0) != 1)
    throw InputError(file, "version", "unsupported plan version (this build reads version 1)");
  const nlohmann::json& traj = need(plan, "trajectory", file, "");
  const nlohmann::json& t = need(traj, "t", file, "trajectory");
  const nlohmann::json& crane = need(traj, "crane", file, "trajectory");
  const nlohmann::json& mobile = need(traj, "mobile", file, "trajectory");
  if (!t.is_array() || t.empty() || crane.size() != t.size() || mobile.size() != t.size())
    throw InputError(file, "trajectory", "t, crane and mobile must be arrays of equal length");

  PlanHeader h;
  h.design = need(plan, "design", file, "");
  h.robots = need(plan, "robots", file, "");
  h.site = need(plan, "site", file, "");
  h.options = need(plan, "options", file, "");
  const nlohmann::json& seed = need(plan, "seed", file, "");
  if (!seed.is_number_unsigned()) throw InputError(file, "seed", "not a non-negative integer");
  h.seed = seed.get<std::uint64_t>();
  h.parts_total = need(h.design, "parts", file, "design").get<int>();
  h.q_crane_start = toVector(crane[0], file, "trajectory.crane[0]");
  h.q_mobile_start = toVector(mobile[0], file, "trajectory.mobile[0]");
  PlanDocument doc(std::move(h));

  // Split the trajectory, grasps and placements by subgoal (its t_begin, t_end].
  const nlohmann::json& subgoals = need(plan, "subgoals", file, "");
  const nlohmann::json& grasps = need(plan, "grasps", file, "");
  const nlohmann::json& placements = need(plan, "placements", file, "");
  // Grasps and placements by subgoal, in one pass each.
  std::vector<nlohmann::json> grasps_of(subgoals.size(), nlohmann::json::array());
  std::vector<nlohmann::json> placements_of(subgoals.size(), nlohmann::json::array());
  const auto fileBySubgoal = [&](const nlohmann::json& items, std::vector<nlohmann::json>& out) {
    for (const auto& item : items) {
      const int k = item.value("subgoal", -1);
      if (k >= 0 && k < static_cast<int>(out.size())) out[k].push_back(item);
    }
  };
  fileBySubgoal(grasps, grasps_of);
  fileBySubgoal(placements, placements_of);
  std::size_t sample = 1;
  for (std::size_t i = 0; i < subgoals.size(); ++i) {
    const std::string where = fmt::format("subgoals[{}]", i);
    const double t_end = need(subgoals[i], "t_end", file, where).get<double>();
    SubgoalRecord r;
    r.meta = subgoals[i];
    for (; sample < t.size() && t[sample].get<double>() <= t_end; ++sample) {
      const std::string at = fmt::format("trajectory[{}]", sample);
      r.t.push_back(t[sample].get<double>());
      r.q_crane.push_back(toVector(crane[sample], file, at));
      r.q_mobile.push_back(toVector(mobile[sample], file, at));
    }
    r.grasps = std::move(grasps_of[i]);
    r.placements = std::move(placements_of[i]);
    try {
      doc.append(r);
    } catch (const std::invalid_argument& e) {
      throw InputError(file, where, e.what());
    }
  }
  if (sample != t.size())
    throw InputError(file, "trajectory", "samples after the last subgoal's t_end");
  return doc;
}

}  // namespace baustelle::planner
