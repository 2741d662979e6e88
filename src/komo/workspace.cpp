#include "komo/workspace.hpp"

namespace baustelle::komo {

KomoWorkspace::KomoWorkspace(const KomoModel& model) {
  const Scene& scene = model.scene();
  const int num_slices = model.numSlices(), substeps = model.substeps();
  for (int r = 0; r < kNumRobots; ++r) {
    const RobotModel& robot = scene.model(r);
    data[r].assign(num_slices, RobotData(robot));
    for (RobotData& d : data[r]) d.X_WB = scene.robots[r].X_WB;
    if (substeps > 1) {
      data_sub[r].assign((num_slices - 1) * (substeps - 1), RobotData(robot));
      for (RobotData& d : data_sub[r]) d.X_WB = scene.robots[r].X_WB;
    }
    Jp[r].resize(3, robot.nq);
    J6[r].resize(6, robot.nq);
  }
  grasps.resize(model.numGrasps());
  objectives.resize(model.numObjectives());
  for (int i = 0; i < model.numObjectives(); ++i) {
    const Objective& o = model.objective(i);
    objectives[i].J.setZero(o.rows, o.num_cols);
    objectives[i].value.setZero(o.rows);
  }
  moving[0].id = static_cast<int>(scene.statics.size());  // distinct from the statics' ids
  pairs.reserve(64);
}

}  // namespace baustelle::komo
