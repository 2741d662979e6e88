// Forward kinematics plus every frame Jacobian, per robot: the inner loop of the trajectory
// optimiser (thousands of configurations per solve).
#include <random>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "robot/data.hpp"
#include "robot/jacobian.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"

#ifndef BAUSTELLE_SOURCE_DIR
#define BAUSTELLE_SOURCE_DIR "."
#endif

namespace {

using namespace baustelle;

std::string robotPath(const std::string& name) {
  return fmt::format("{}/data/robots/{}.urdf", BAUSTELLE_SOURCE_DIR, name);
}

// 64 random configurations within the limits (continuous joints in [-pi, pi]), seeded.
std::vector<Eigen::VectorXd> randomConfigurations(const RobotModel& model) {
  std::mt19937_64 rng(7);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 64; ++k) {
    Eigen::VectorXd q(model.nq);
    for (int i = 0; i < model.nq; ++i) {
      const double lo = std::isfinite(model.q_lower[i]) ? model.q_lower[i] : -M_PI;
      const double hi = std::isfinite(model.q_upper[i]) ? model.q_upper[i] : M_PI;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    qs.push_back(q);
  }
  return qs;
}

void BM_ForwardKinematics(benchmark::State& state, const std::string& robot) {
  const RobotModel model = loadUrdf(robotPath(robot));
  RobotData data(model);
  const auto qs = randomConfigurations(model);
  std::size_t k = 0;
  for (auto _ : state) {
    forwardKinematics(model, data, qs[k++ % qs.size()]);
    benchmark::DoNotOptimize(data.X_WL.back());
  }
}

void BM_FkAndAllFrameJacobians(benchmark::State& state, const std::string& robot) {
  const RobotModel model = loadUrdf(robotPath(robot));
  RobotData data(model);
  const auto qs = randomConfigurations(model);
  Eigen::MatrixXd J(6, model.nq);
  std::size_t k = 0;
  for (auto _ : state) {
    forwardKinematics(model, data, qs[k++ % qs.size()]);
    for (int f = 0; f < model.numLinks(); ++f) {
      frameJacobian(model, data, f, J);
      benchmark::DoNotOptimize(J.data());
    }
  }
  state.counters["frames"] = model.numLinks();
}

void BM_FkCollisionPosesAndPointJacobians(benchmark::State& state, const std::string& robot) {
  const RobotModel model = loadUrdf(robotPath(robot));
  RobotData data(model);
  const auto qs = randomConfigurations(model);
  Eigen::MatrixXd J(3, model.nq);
  std::size_t k = 0;
  for (auto _ : state) {
    forwardKinematics(model, data, qs[k++ % qs.size()]);
    computeCollisionPoses(model, data);
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      pointJacobian(model, data, model.bodies[b].link, data.X_WS[b].translation(), J);
      benchmark::DoNotOptimize(J.data());
    }
  }
  state.counters["bodies"] = static_cast<double>(model.bodies.size());
}

BENCHMARK_CAPTURE(BM_ForwardKinematics, crane, std::string("crane"))->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(BM_ForwardKinematics, mobile, std::string("mobile"))
    ->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(BM_FkAndAllFrameJacobians, crane, std::string("crane"))
    ->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(BM_FkAndAllFrameJacobians, mobile, std::string("mobile"))
    ->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(BM_FkCollisionPosesAndPointJacobians, crane, std::string("crane"))
    ->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(BM_FkCollisionPosesAndPointJacobians, mobile, std::string("mobile"))
    ->Unit(benchmark::kNanosecond);

}  // namespace
