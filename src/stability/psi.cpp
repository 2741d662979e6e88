#include "stability/psi.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace baustelle {
namespace {

constexpr size_t kMaxCacheEntries = 1 << 14;

int valueIndex(const Eigen::SparseMatrix<double>& m, int row, int col) {
  const int* inner = m.innerIndexPtr();
  const int begin = m.outerIndexPtr()[col], end = m.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(inner + begin, inner + end, row);
  if (it == inner + end || *it != row) throw std::logic_error("laplacian entry missing");
  return static_cast<int>(it - inner);
}

void checkIndex(int part, int n, const char* what) {
  if (part < 0 || part >= n) {
    throw std::invalid_argument(
        fmt::format("{} part index {} out of range (design has {} parts)", what, part, n));
  }
}

}  // namespace

PsiWorkspace::PsiWorkspace(const StabilityModel& model) : n_(model.size()) {
  member_.assign(n_, 0);
  supported_.assign(n_, 0);
  queue_.reserve(n_);
  members_.reserve(n_);
  active_interfaces_.reserve(model.interfaces.size());
  force_.resize(model.interfaces.size());
  couple_.resize(model.interfaces.size());
  rhs_.setZero(n_, 3);
  sol_.setZero(n_, 3);
  if (n_ == 0) return;

  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < n_; ++i) triplets.emplace_back(i, i, 1.0);
  for (const ContactInterface& c : model.interfaces) {
    if (c.body0 == Interface::kGround) continue;
    triplets.emplace_back(std::max(c.body0, c.body1), std::min(c.body0, c.body1), 0.0);
  }
  laplacian_.resize(n_, n_);
  laplacian_.setFromTriplets(triplets.begin(), triplets.end());
  laplacian_.makeCompressed();
  diag_entry_.resize(n_);
  for (int i = 0; i < n_; ++i) diag_entry_[i] = valueIndex(laplacian_, i, i);
  iface_entry_.assign(model.interfaces.size(), -1);
  for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
    const ContactInterface& c = model.interfaces[k];
    if (c.body0 == Interface::kGround) continue;
    iface_entry_[k] =
        valueIndex(laplacian_, std::max(c.body0, c.body1), std::min(c.body0, c.body1));
  }
  // The pattern is fixed for the workspace's life (explicit zeros), so one symbolic analysis
  // serves every query.
  ldlt_.analyzePattern(laplacian_);
}

void PsiWorkspace::setCacheEnabled(bool enabled) {
  cache_enabled_ = enabled;
  cache_.clear();
  cached_placed_.clear();
}

void PsiWorkspace::beginSet() {
  if (++epoch_ == 0) {  // wrapped: old stamps could alias
    std::fill(member_.begin(), member_.end(), 0);
    epoch_ = 1;
  }
  members_.clear();
}

void PsiWorkspace::addMember(int part, const char* what) {
  checkIndex(part, n_, what);
  if (member_[part] == epoch_) {
    throw std::invalid_argument(
        fmt::format("part index {} appears twice in the placed and new parts", part));
  }
  member_[part] = epoch_;
  members_.push_back(part);
}

double psiNeighbors(const StabilityModel& model, PsiWorkspace& ws, std::span<const int> placed,
                    std::span<const int> new_parts, const NeighborsOptions& options) {
  ws.beginSet();
  for (int u : placed) ws.addMember(u, "placed");
  for (int w : new_parts) {  // validate W before counting (W members are stamped epoch + 0)
    checkIndex(w, ws.n_, "new");
    if (ws.member(w)) {
      throw std::invalid_argument(
          fmt::format("part index {} appears twice in the placed and new parts", w));
    }
  }
  if (new_parts.empty()) return 0.0;
  // Reject repeats inside W with the queue as a scratch list.
  ws.queue_.assign(new_parts.begin(), new_parts.end());
  std::sort(ws.queue_.begin(), ws.queue_.end());
  if (std::adjacent_find(ws.queue_.begin(), ws.queue_.end()) != ws.queue_.end()) {
    throw std::invalid_argument("a part appears twice in the new parts");
  }
  long total = 0;
  for (int w : new_parts) {
    const StabilityPart& p = model.parts[w];
    int count = p.on_ground ? 1 : 0;
    for (int nb : p.neighbours) count += ws.member(nb) ? 1 : 0;
    total += count;
    if (options.count_earlier_new_parts) ws.addMember(w, "new");
  }
  return -static_cast<double>(total) / static_cast<double>(new_parts.size());
}

double psiNeighbors(const Design& design, std::span<const int> placed,
                    std::span<const int> new_parts, const NeighborsOptions& options) {
  // Same neighbour sets as makeStabilityModel, without its mass properties.
  const int n = design.size();
  std::vector<std::vector<int>> nbrs(n);
  std::vector<char> ground(n, 0);
  for (int i = 0; i < n; ++i) {
    if (i < static_cast<int>(design.neighbours.size())) nbrs[i] = design.neighbours[i];
    ground[i] = design.parts[i].ground ? 1 : 0;
  }
  for (const Interface& in : design.interfaces) {
    if (in.a < 0 || in.a >= n) continue;
    if (in.b == Interface::kGround) {
      ground[in.a] = 1;
    } else if (in.b >= 0 && in.b < n) {
      nbrs[in.a].push_back(in.b);
      nbrs[in.b].push_back(in.a);
    }
  }
  std::vector<char> placed_mark(n, 0), new_mark(n, 0);
  for (int u : placed) {
    checkIndex(u, n, "placed");
    if (placed_mark[u]) throw std::invalid_argument(fmt::format("part index {} repeated", u));
    placed_mark[u] = 1;
  }
  for (int w : new_parts) {
    checkIndex(w, n, "new");
    if (placed_mark[w] || new_mark[w]) {
      throw std::invalid_argument(
          fmt::format("part index {} appears twice in the placed and new parts", w));
    }
    new_mark[w] = 1;
  }
  if (new_parts.empty()) return 0.0;
  long total = 0;
  for (int w : new_parts) {
    auto& nb = nbrs[w];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    int count = ground[w];
    for (int j : nb) count += placed_mark[j];
    total += count;
    if (options.count_earlier_new_parts) placed_mark[w] = 1;
  }
  return -static_cast<double>(total) / static_cast<double>(new_parts.size());
}

double PsiWorkspace::solveMembers(const StabilityModel& model) {
  active_interfaces_.clear();
  if (members_.empty()) return 0.0;

  // Parts connected to the ground through interfaces inside the set.
  for (int i : members_) supported_[i] = 0;
  queue_.clear();
  for (int i : members_) {
    if (model.parts[i].on_ground) {
      supported_[i] = 1;
      queue_.push_back(i);
    }
  }
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int i = queue_[head];
    for (int k : model.parts[i].interfaces) {
      const int j = model.otherBody(k, i);
      if (j >= 0 && member(j) && !supported_[j]) {
        supported_[j] = 1;
        queue_.push_back(j);
      }
    }
  }
  const auto inSystem = [&](int body) {
    return body == Interface::kGround || (member(body) && supported_[body]);
  };

  // Grounded Laplacian of the supported parts; identity rows for every other part keep the
  // analysed pattern valid.
  double* val = laplacian_.valuePtr();
  std::fill(val, val + laplacian_.nonZeros(), 0.0);
  for (int i = 0; i < n_; ++i) val[diag_entry_[i]] = 1.0;
  rhs_.setZero();
  for (int i : queue_) {
    val[diag_entry_[i]] = 0.0;
    rhs_(i, 2) = model.parts[i].weight;
    for (int k : model.parts[i].interfaces) {
      const ContactInterface& c = model.interfaces[k];
      if (!inSystem(c.body0) || !inSystem(c.body1)) continue;
      val[diag_entry_[i]] += 1.0;
      if (c.body1 == i) {
        if (c.body0 != Interface::kGround) val[iface_entry_[k]] -= 1.0;
        active_interfaces_.push_back(k);
      }
    }
  }
  ldlt_.factorize(laplacian_);
  if (ldlt_.info() != Eigen::Success) throw std::logic_error("statics Laplacian not SPD");

  // Forces f = A^T y.
  sol_ = ldlt_.solve(rhs_);
  const auto potential = [&](int body) -> Vec3 {
    return body == Interface::kGround ? Vec3::Zero() : Vec3(sol_.row(body).transpose());
  };
  rhs_.setZero();
  for (size_t a = 0; a < active_interfaces_.size(); ++a) {
    const ContactInterface& c = model.interfaces[active_interfaces_[a]];
    const Vec3 f = potential(c.body1) - potential(c.body0);
    force_[a] = f;
    // rhs = -M: the free moment each part is left with.
    rhs_.row(c.body1) -= ((c.centroid_W - model.parts[c.body1].com_W).cross(f)).transpose();
    if (c.body0 != Interface::kGround) {
      rhs_.row(c.body0) += ((c.centroid_W - model.parts[c.body0].com_W).cross(f)).transpose();
    }
  }
  // Couples tau = A^T z with (A A^T) z = -M.
  sol_ = ldlt_.solve(rhs_);
  double torques = 0;
  for (size_t a = 0; a < active_interfaces_.size(); ++a) {
    const ContactInterface& c = model.interfaces[active_interfaces_[a]];
    couple_[a] = potential(c.body1) - potential(c.body0);
    torques += couple_[a].norm();
  }
  return torques;
}

double psiStatics(const StabilityModel& model, PsiWorkspace& ws, std::span<const int> placed,
                  std::span<const int> new_parts) {
  if (ws.cache_enabled_) {
    if (!std::equal(placed.begin(), placed.end(), ws.cached_placed_.begin(),
                    ws.cached_placed_.end())) {
      ws.cache_.clear();
      ws.cached_placed_.assign(placed.begin(), placed.end());
    }
    ws.key_.assign(new_parts.begin(), new_parts.end());
    std::sort(ws.key_.begin(), ws.key_.end());
    const auto it = ws.cache_.find(ws.key_);
    if (it != ws.cache_.end()) {
      ++ws.cache_hits_;
      return it->second;
    }
  }
  ws.beginSet();
  for (int u : placed) ws.addMember(u, "placed");
  for (int w : new_parts) ws.addMember(w, "new");
  const double psi =
      ws.members_.empty() ? 0.0 : ws.solveMembers(model) / static_cast<double>(ws.members_.size());
  if (ws.cache_enabled_) {
    if (ws.cache_.size() >= kMaxCacheEntries) ws.cache_.clear();
    ws.cache_.emplace(ws.key_, psi);
  }
  return psi;
}

double psiStatics(const Design& design, std::span<const int> placed,
                  std::span<const int> new_parts) {
  const StabilityModel model = makeStabilityModel(design);
  PsiWorkspace ws(model);
  return psiStatics(model, ws, placed, new_parts);
}

StaticsSolution solveStatics(const StabilityModel& model, PsiWorkspace& ws,
                             std::span<const int> parts) {
  ws.beginSet();
  for (int p : parts) ws.addMember(p, "state");
  StaticsSolution s;
  s.torques = ws.solveMembers(model);
  s.psi = parts.empty() ? 0.0 : s.torques / static_cast<double>(parts.size());
  s.interfaces = ws.active_interfaces_;
  s.force_W.assign(ws.force_.begin(), ws.force_.begin() + static_cast<long>(s.interfaces.size()));
  s.couple_W.assign(ws.couple_.begin(),
                    ws.couple_.begin() + static_cast<long>(s.interfaces.size()));
  for (int p : parts) {
    if (!ws.supported_[p]) s.unsupported.push_back(p);
  }
  return s;
}

}  // namespace baustelle
