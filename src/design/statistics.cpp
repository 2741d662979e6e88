#include "design/statistics.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

namespace baustelle {

namespace {

std::vector<std::vector<int>> adjacency(const Design& design) {
  const int n = design.size();
  if (static_cast<int>(design.neighbours.size()) == n) return design.neighbours;
  std::vector<std::vector<int>> adj(n);
  for (const Interface& c : design.interfaces) {
    if (c.b == Interface::kGround || c.a < 0 || c.a >= n || c.b < 0 || c.b >= n) continue;
    adj[c.a].push_back(c.b);
    adj[c.b].push_back(c.a);
  }
  for (auto& list : adj) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return adj;
}

/// Sizes of the connected components of the parts selected by keep, largest first.
std::vector<int> componentSizes(const std::vector<std::vector<int>>& adj,
                                const std::vector<bool>& keep) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> label(n, -1), sizes;
  for (int s = 0; s < n; ++s) {
    if (!keep[s] || label[s] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    std::vector<int> stack = {s};
    label[s] = id;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      ++sizes[id];
      for (int v : adj[u]) {
        if (keep[v] && label[v] < 0) {
          label[v] = id;
          stack.push_back(v);
        }
      }
    }
  }
  std::sort(sizes.rbegin(), sizes.rend());
  return sizes;
}

}  // namespace

DesignStatistics designStatistics(const Design& design) {
  DesignStatistics s;
  const int n = design.size();
  s.parts = n;
  if (n == 0) return s;
  Aabb box;
  s.face_area_min = std::numeric_limits<double>::infinity();
  for (const Part& part : design.parts) {
    box.extend(boundingBox(part.geometry, part.X_WP));
    const int nf = static_cast<int>(part.geometry.faces.size());
    double largest = 0, second = 0;
    for (int f = 0; f < nf; ++f) {
      const double a = faceArea(part.geometry, f);
      if (a > largest) {
        second = largest;
        largest = a;
      } else if (a > second) {
        second = a;
      }
    }
    const double area = 0.5 * (largest + second);
    s.shell_area += area;
    s.face_area_min = std::min(s.face_area_min, area);
    s.face_area_max = std::max(s.face_area_max, area);
    ++s.sides_histogram[nf - 2];
    s.total_mass += part.mass;
    if (part.ground) ++s.ground_parts;
  }
  s.extent_W = box.size();
  s.apex = box.hi.z();
  s.face_area_mean = s.shell_area / n;

  const std::vector<std::vector<int>> adj = adjacency(design);
  long degree_sum = 0;
  for (const auto& list : adj) degree_sum += static_cast<long>(list.size());
  s.mean_degree = static_cast<double>(degree_sum) / n;
  std::vector<bool> ground(n), all(n, true);
  for (int i = 0; i < n; ++i) ground[i] = design.parts[i].ground;
  s.ground_groups = componentSizes(adj, ground);
  s.neighbour_graph_connected = componentSizes(adj, all).size() == 1;
  for (const Interface& c : design.interfaces) {
    ++(c.b == Interface::kGround ? s.ground_interfaces : s.interfaces);
  }
  return s;
}

std::string formatDesignStatistics(const DesignStatistics& s) {
  std::string sides;
  int total = 0;
  for (const auto& [k, count] : s.sides_histogram) total += count;
  for (const auto& [k, count] : s.sides_histogram) {
    sides += fmt::format("{}{}: {} ({:.0f}%)", sides.empty() ? "" : ", ", k, count,
                         100.0 * count / std::max(total, 1));
  }
  std::string groups;
  for (int g : s.ground_groups) groups += fmt::format("{}{}", groups.empty() ? "" : "/", g);
  if (groups.empty()) groups = "none";
  std::string out;
  out += fmt::format("parts            {}\n", s.parts);
  out += fmt::format("plan extents     {:.2f} x {:.2f} m, apex {:.2f} m\n", s.extent_W.x(),
                     s.extent_W.y(), s.apex);
  out += fmt::format(
      "shell area       {:.1f} m^2 (face area mean {:.3f}, min {:.3f}, max {:.3f} "
      "m^2)\n",
      s.shell_area, s.face_area_mean, s.face_area_min, s.face_area_max);
  out += fmt::format("sides per part   {}\n", sides);
  out += fmt::format("mean degree      {:.2f} neighbours{}\n", s.mean_degree,
                     s.neighbour_graph_connected ? "" : " (graph NOT connected)");
  out += fmt::format("ground parts     {} in {} group{} ({})\n", s.ground_parts,
                     s.ground_groups.size(), s.ground_groups.size() == 1 ? "" : "s", groups);
  out += fmt::format("interfaces       {} between parts, {} with the ground\n", s.interfaces,
                     s.ground_interfaces);
  out += fmt::format("total mass       {:.0f} kg\n", s.total_mass);
  return out;
}

}  // namespace baustelle
