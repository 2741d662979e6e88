#pragma once
// Shared test fixture: the default pavilion (generateDesign("buga", {}, 1)), both robots and the
// site layout, built once per test binary.

#include <memory>
#include <string>
#include <vector>

#include "design/generate.hpp"
#include "komo/scene.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"

namespace baustelle::komo::test {

struct World {
  Design design;
  RobotModel crane, mobile;
  SiteLayout layout;
};

inline const World& pavilion() {
  static const World world = [] {
    World w;
    w.design = generateDesign("buga", {}, 1);
    const std::string dir = BAUSTELLE_SOURCE_DIR "/data/robots/";
    w.crane = loadUrdf(dir + "crane.urdf");
    w.mobile = loadUrdf(dir + "mobile.urdf");
    w.layout = computeSiteLayout(w.design, w.crane, w.mobile);
    return w;
  }();
  return world;
}

/// Parts of design that neighbour part and lie below it (centroid height), the placement
/// context "neighbours below already placed".
inline std::vector<int> neighboursBelow(const Design& design, int part) {
  std::vector<int> out;
  const double z = design.parts[part].X_WP.translation().z();
  for (const int n : design.neighbours[part])
    if (design.parts[n].X_WP.translation().z() < z) out.push_back(n);
  return out;
}

/// The scene for placing `parts` with `placed` already built.
inline Scene sceneFor(const World& w, const std::vector<int>& parts, const std::vector<int>& placed,
                      const SceneOptions& options = {}) {
  return makeScene(w.design, w.crane, w.mobile, w.layout, placed, parts, options);
}

}  // namespace baustelle::komo::test
