#include "komo/problem.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "geometry/distance.hpp"
#include "geometry/polygon2d.hpp"
#include "komo/so3.hpp"
#include "robot/jacobian.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {

const char* problemName(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kPose:
      return "pose";
    case ProblemKind::kSequence:
      return "seq";
    case ProblemKind::kFull:
      return "full";
  }
  return "?";
}

namespace {

Aabb inflated(const Aabb& box, double margin) {
  Aabb b = box;
  b.lo.array() -= margin;
  b.hi.array() += margin;
  return b;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction

KomoProblem::KomoProblem(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                         ProblemKind kind, const KomoOptions& options)
    : scene_(scene), skeleton_(skeleton), start_(start), kind_(kind), options_(options) {
  if (skeleton_.empty()) throw std::invalid_argument("komo: empty skeleton");
  if (options_.slices_per_phase < 2)
    throw std::invalid_argument("komo: slices_per_phase must be at least 2");
  for (int r = 0; r < kNumRobots; ++r)
    if (start_.q(r).size() != scene_.model(r).nq)
      throw std::invalid_argument(fmt::format("komo: start configuration of the {} has size {}",
                                              robotName(r), start_.q(r).size()));
  schedule_ = analyseSkeleton(skeleton_);
  if (kind_ == ProblemKind::kFull) {
    static_substeps_ = std::max(1, options_.collision_substeps);
    cross_substeps_ = std::max(1, options_.cross_substeps);
    substeps_ = std::lcm(static_substeps_, cross_substeps_);
  }
  for (const PartSchedule& s : schedule_) {
    if (std::find(scene_.active_parts.begin(), scene_.active_parts.end(), s.part) ==
        scene_.active_parts.end())
      throw std::invalid_argument(
          fmt::format("komo: part {} of the skeleton is not an active part of the scene",
                      scene_.design->parts[s.part].id));
  }
  buildSlices();
  buildObjectives();
  finalise();

  for (int r = 0; r < kNumRobots; ++r) {
    const RobotModel& model = scene_.model(r);
    data_[r].assign(slices_.size(), RobotData(model));
    for (RobotData& d : data_[r]) d.X_WB = scene_.robots[r].X_WB;
    if (substeps_ > 1) {
      data_sub_[r].assign((slices_.size() - 1) * (substeps_ - 1), RobotData(model));
      for (RobotData& d : data_sub_[r]) d.X_WB = scene_.robots[r].X_WB;
    }
    Jp_[r].resize(3, model.nq);
    J6_[r].resize(6, model.nq);
    std::vector<std::string> names;
    for (const CollisionBody& b : model.bodies)
      names.push_back(std::string(robotName(r)) + " " + b.name);
    body_names_.push_back(std::move(names));
  }
  grasp_state_.resize(grasps_.size());
  for (const PartSchedule& s : schedule_)
    part_names_.push_back(scene_.design->parts[s.part].id + " (held)");
  moving_[0].id = static_cast<int>(scene_.statics.size());  // distinct from the statics' ids
  pairs_.reserve(64);
}

int KomoProblem::scheduleIndex(int part) const {
  for (int i = 0; i < static_cast<int>(schedule_.size()); ++i)
    if (schedule_[i].part == part) return i;
  return -1;
}

void KomoProblem::buildSlices() {
  const int K = static_cast<int>(skeleton_.size());
  const int ns = static_cast<int>(schedule_.size());
  const int nqc = scene_.model(kCrane).nq, nqm = scene_.model(kMobile).nq;
  const double T = options_.phase_duration;
  action_slice_.assign(K, -1);
  const auto blankSlice = [&]() {
    SliceInfo s;
    s.mode.assign(ns, PartMode::kStock);
    s.grasp.assign(ns, -1);
    s.tool_rule.assign(ns, {{0, 0}});
    s.ground_skip.assign(ns, 0);
    s.near_target.assign(ns, 0);
    return s;
  };
  if (kind_ == ProblemKind::kPose) {
    grasp_of_action_.assign(K, -1);
    int offset = 0;
    for (int k = 0; k < K; ++k) {
      if (skeleton_[k].kind != ActionKind::kPlace) continue;
      SliceInfo s = blankSlice();
      s.time = (k + 1) * T;
      s.present[kMobile] = true;
      s.q_offset[kMobile] = offset;
      offset += nqm;
      for (int i = 0; i < ns; ++i) {
        const bool before = schedule_[i].place < k;
        const bool self = schedule_[i].place == k;
        s.mode[i] = before || self ? PartMode::kPlaced : PartMode::kStock;
        if (self) s.tool_rule[i][kMobile] = 2;  // touch and fitPose put the gripper there
        if (self) s.near_target[i] = 1;
      }
      action_slice_[k] = static_cast<int>(slices_.size());
      grasp_of_action_[k] = static_cast<int>(grasps_.size());
      grasps_.push_back(GraspInfo{skeleton_[k].part, kMobile, Mat3::Identity()});
      slices_.push_back(std::move(s));
    }
    grasp_offset_ = offset;
    return;
  }
  const int n = kind_ == ProblemKind::kSequence ? 1 : options_.slices_per_phase;
  const int S = K * n;
  for (int k = 0; k < K; ++k) action_slice_[k] = (k + 1) * n;
  const auto endOf = [&](int k) { return k < 0 ? 0 : (k < K ? action_slice_[k] : S); };
  for (const PartSchedule& p : schedule_) {
    grasps_.push_back(GraspInfo{p.part, kCrane, Mat3::Identity()});
    grasps_.push_back(GraspInfo{p.part, kMobile, Mat3::Identity()});
  }
  for (int t = 0; t <= S; ++t) {
    SliceInfo s = blankSlice();
    s.time = t * T / n;
    s.present = {{true, true}};
    if (t > 0) {
      s.q_offset[kCrane] = (t - 1) * (nqc + nqm);
      s.q_offset[kMobile] = (t - 1) * (nqc + nqm) + nqc;
    }
    for (int i = 0; i < ns; ++i) {
      const PartSchedule& p = schedule_[i];
      const int e_pick = endOf(p.pick), e_ho = endOf(p.handover), e_pl = endOf(p.place);
      if (t < e_pick) {
        s.mode[i] = PartMode::kStock;
      } else if (t < e_ho) {
        s.mode[i] = PartMode::kHeldByCrane;
        s.grasp[i] = p.crane_grasp;
      } else if (t < e_pl) {
        s.mode[i] = PartMode::kHeldByMobile;
        s.grasp[i] = p.mobile_grasp;
      } else {
        s.mode[i] = PartMode::kPlaced;
      }
      // Tool vs part: skipped while held (rigid) and at the slices where the switch equalities
      // already make them touch (the switch itself, and in P_full the slice before it, which
      // zero velocity makes equal): a margin-0 hinge there would duplicate the touch equality
      // with a kink at the solution. The normal margin otherwise (blended in between slices).
      auto& rule = s.tool_rule[i];
      const bool full = kind_ == ProblemKind::kFull;
      if ((t >= e_pick && t < e_ho) || (full && t == e_pick - 1) || t == e_ho) rule[kCrane] = 2;
      if ((t >= e_ho && t < e_pl) || (full && t == e_ho - 1) || t == e_pl) rule[kMobile] = 2;
      // At the approach and retreat poses the tool stands just off the part: margin 0.
      if (full && options_.approach_distance > 0) {
        if (t == e_pick - 2 || t == e_ho + 1) rule[kCrane] = 1;
        if (t == e_ho - 2 || t == e_pl + 1) rule[kMobile] = 1;
      }
      // The picked part rests on the ground at the pick (skipped: the pick equality puts it
      // there) and may touch it until it is lifted (margin 0).
      const int e_lift = p.lift >= 0 ? endOf(p.lift) : e_pick + 1;
      if (t == e_pick) s.ground_skip[i] = 2;
      if (t > e_pick && t < e_lift) s.ground_skip[i] = 1;
      // In P_full the slice before the place equals it (zero velocity): the held part is at its
      // target, where its clearance to the ground and its placed neighbours is only the part
      // scale's gap (a few cm for bricks): margin 0 there, blended in from the slice before.
      if ((full && t == e_pl - 1) || t == e_pl) s.near_target[i] = 1;
    }
    slices_.push_back(std::move(s));
  }
  grasp_offset_ = S * (nqc + nqm);
}

KomoProblem::Objective& KomoProblem::add(Type type, Block block, std::string name, int rows) {
  Objective o;
  o.type = type;
  o.block = block;
  o.name = std::move(name);
  o.rows = rows;
  objectives_.push_back(std::move(o));
  return objectives_.back();
}

void KomoProblem::addCols(Objective& o, int offset, int size) {
  if (offset < 0) return;
  for (const ColBlock& c : o.cols)
    if (c.offset == offset) return;
  o.cols.push_back({offset, size});
  o.num_cols += size;
}

void KomoProblem::addSliceCols(Objective& o, int slice, int robot) {
  if (slice < 0 || slice >= numSlices() || !slices_[slice].present[robot]) return;
  addCols(o, slices_[slice].q_offset[robot], scene_.model(robot).nq);
}

void KomoProblem::addGraspCols(Objective& o, int g) { addCols(o, graspOffset(g), 6); }

void KomoProblem::buildObjectives() {
  const Design& design = *scene_.design;
  const auto partId = [&](int part) { return design.parts[part].id; };
  // Collision rows at slice t, or at substep sub of the interval (t, t + 1) with the modes of t.
  const auto collisionObjectives = [&](int t, int sub) {
    const SliceInfo& s = slices_[t];
    const std::string at =
        sub == 0 ? fmt::format("@{}", t) : fmt::format("@{}+{}/{}", t, sub, substeps_);
    const auto robotCols = [&](Objective& o, int r) {
      addSliceCols(o, t, r);
      if (sub > 0) addSliceCols(o, t + 1, r);
    };
    const bool statics = sub % (substeps_ / static_substeps_) == 0;
    const bool cross = sub % (substeps_ / cross_substeps_) == 0;
    for (int r = 0; r < kNumRobots && statics; ++r) {
      if (!s.present[r]) continue;
      Objective& o = add(Type::kCollisionStatic, Block::kInequality,
                         fmt::format("collision {} {}", robotName(r), at), 1);
      o.slice = t;
      o.sub = sub;
      o.robot = r;
      robotCols(o, r);
      if (o.num_cols == 0) objectives_.pop_back();
    }
    bool any_held = false;
    for (int i = 0; i < static_cast<int>(schedule_.size()); ++i) {
      const int g = s.grasp[i];
      if (g < 0) continue;
      any_held = true;
      if (!statics) continue;
      Objective& o = add(Type::kCollisionStatic, Block::kInequality,
                         fmt::format("collision held {} {}", partId(schedule_[i].part), at), 1);
      o.slice = t;
      o.sub = sub;
      o.robot = grasps_[g].robot;
      o.sched = i;
      o.grasp = g;
      robotCols(o, grasps_[g].robot);
      addGraspCols(o, g);
    }
    const bool both = s.present[kCrane] && s.present[kMobile];
    if ((both || any_held) && cross) {
      Objective& o =
          add(Type::kCollisionCross, Block::kInequality, fmt::format("collision cross {}", at), 1);
      o.slice = t;
      o.sub = sub;
      robotCols(o, kCrane);
      robotCols(o, kMobile);
      for (int i = 0; i < static_cast<int>(schedule_.size()); ++i)
        if (s.grasp[i] >= 0) addGraspCols(o, s.grasp[i]);
      if (o.num_cols == 0) objectives_.pop_back();
    }
  };
  const auto touch = [&](int g) {
    const std::string name =
        fmt::format("touch {} {}", robotName(grasps_[g].robot), partId(grasps_[g].part));
    if (grasps_[g].robot != kCrane) {
      Objective& o = add(Type::kTouch, Block::kEquality, name, 1);
      o.grasp = g;
      addGraspCols(o, g);
      return;
    }
    // The face pointing up in the stock: the hook lands on it.
    const int part = grasps_[g].part;
    const ConvexPolytope& poly = scene_.polytope(part);
    const Mat3& R_s = scene_.X_WP_stock[part].linear();
    int f = 0;
    for (int k = 1; k < static_cast<int>(poly.faces.size()); ++k)
      if ((R_s * faceNormal(poly, k)).z() > (R_s * faceNormal(poly, f)).z()) f = k;
    const Vec3 normal = faceNormal(poly, f);
    Objective& o = add(Type::kTouchFace, Block::kEquality, name, 3);
    o.grasp = g;
    o.face_n = normal;
    o.face_c = faceCentroid(poly, f);
    addGraspCols(o, g);
    const std::vector<int>& face = poly.faces[f];
    const int ne = static_cast<int>(face.size());
    // (o may dangle from here on: add() grows objectives_.)
    Objective& in = add(Type::kTouchFaceInside, Block::kInequality, name + " inside", ne);
    in.grasp = g;
    in.face_n = normal;
    for (int k = 0; k < ne; ++k) {
      const Vec3& a = poly.vertices[face[k]];
      const Vec3 m = (poly.vertices[face[(k + 1) % ne]] - a).cross(in.face_n).normalized();
      in.edge_m.push_back(m);
      in.edge_b.push_back(m.dot(a) - options_.crane_face_inset);
    }
    addGraspCols(in, g);
  };
  const auto poseEquality = [&](std::string name, int t, int g_lhs, int g_rhs, const Pose& X_rhs) {
    Objective& o = add(Type::kPoseEquality, Block::kEquality, std::move(name), 6);
    o.slice = t;
    o.lhs.grasp = g_lhs;
    o.rhs.grasp = g_rhs;
    o.rhs.X_W = X_rhs;
    for (const int g : {g_lhs, g_rhs}) {
      if (g < 0) continue;
      addSliceCols(o, t, grasps_[g].robot);
      addGraspCols(o, g);
    }
  };

  if (kind_ == ProblemKind::kPose) {
    const int nqm = scene_.model(kMobile).nq;
    for (int k = 0; k < static_cast<int>(skeleton_.size()); ++k) {
      if (skeleton_[k].kind != ActionKind::kPlace) continue;
      const int t = action_slice_[k], g = grasp_of_action_[k], part = skeleton_[k].part;
      touch(g);
      poseEquality(fmt::format("fitPose {} @{}", partId(part), t), t, g, -1,
                   scene_.X_WP_target[part]);
      Objective& c = add(Type::kCostPose, Block::kResidual, fmt::format("pose cost @{}", t), nqm);
      c.diagonal = true;
      c.slice = t;
      c.robot = kMobile;
      c.weight = options_.pose_weight;
      addSliceCols(c, t, kMobile);
      collisionObjectives(t, 0);
    }
    return;
  }

  const int S = numSlices() - 1;
  const int n = kind_ == ProblemKind::kSequence ? 1 : options_.slices_per_phase;
  for (int g = 0; g < numGrasps(); ++g) touch(g);
  for (const PartSchedule& p : schedule_) {
    const int part = p.part;
    const int e_pick = action_slice_[p.pick], e_ho = action_slice_[p.handover],
              e_pl = action_slice_[p.place];
    poseEquality(fmt::format("pick {} @{}", partId(part), e_pick), e_pick, p.crane_grasp, -1,
                 scene_.X_WP_stock[part]);
    poseEquality(fmt::format("handover {} @{}", partId(part), e_ho), e_ho, p.mobile_grasp,
                 p.crane_grasp, Pose::Identity());
    poseEquality(fmt::format("fitPose {} @{}", partId(part), e_pl), e_pl, p.mobile_grasp, -1,
                 scene_.X_WP_target[part]);
    const ConvexPolytope& poly = scene_.polytope(part);
    const int nv = static_cast<int>(poly.vertices.size());
    if (p.lift >= 0) {
      const int t = action_slice_[p.lift];
      Objective& o = add(Type::kAbove, Block::kInequality,
                         fmt::format("postLift {} @{}", partId(part), t), nv);
      o.slice = t;
      o.grasp = p.crane_grasp;
      o.z_ref = 0.0;
      o.margin = options_.lift_margin;
      addSliceCols(o, t, kCrane);
      addGraspCols(o, p.crane_grasp);
    }
    {
      double z_top = -std::numeric_limits<double>::infinity();
      std::vector<Eigen::Vector2d> plan;
      for (const Vec3& v : poly.vertices) {
        const Vec3 w = scene_.X_WP_target[part] * v;
        z_top = std::max(z_top, w.z());
        plan.push_back(w.head<2>());
      }
      Objective& o = add(Type::kAbove, Block::kInequality,
                         fmt::format("preHandover height {} @{}", partId(part), e_ho), nv);
      o.slice = e_ho;
      o.grasp = p.crane_grasp;
      o.z_ref = z_top;
      o.margin = options_.handover_margin;
      addSliceCols(o, e_ho, kCrane);
      addGraspCols(o, p.crane_grasp);
      const std::vector<Eigen::Vector2d> hull = convexHull2d(plan);
      std::vector<Eigen::Vector3d> planes;
      for (std::size_t e = 0; e < hull.size(); ++e) {
        const Eigen::Vector2d d = hull[(e + 1) % hull.size()] - hull[e];
        const double len = d.norm();
        if (len < 1e-9) continue;
        const Eigen::Vector2d a(d.y() / len, -d.x() / len);
        planes.emplace_back(a.x(), a.y(), a.dot(hull[e]));
      }
      Objective& f = add(Type::kFootprint, Block::kInequality,
                         fmt::format("preHandover footprint {} @{}", partId(part), e_ho),
                         static_cast<int>(planes.size()));
      f.slice = e_ho;
      f.grasp = p.crane_grasp;
      f.halfplanes = std::move(planes);
      addSliceCols(f, e_ho, kCrane);
      addGraspCols(f, p.crane_grasp);
    }
  }
  if (kind_ == ProblemKind::kFull && options_.approach_distance > 0) {
    // Pre-grasp and retreat: FK(tool) shifted back along the approach axis, times X_HP, equals
    // the part's pose from its current mode.
    const auto approach = [&](const char* what, int t, int g, int g_rhs, const Pose& X_rhs) {
      if (t < 1 || t > S) return;
      const Vec3 offset = options_.approach_distance * scene_.robots[grasps_[g].robot].approach_H;
      poseEquality(fmt::format("{} {} {} @{}", what, robotName(grasps_[g].robot),
                               partId(grasps_[g].part), t),
                   t, g, g_rhs, X_rhs);
      objectives_.back().lhs.offset_H = offset;
    };
    for (const PartSchedule& p : schedule_) {
      const int e_pick = action_slice_[p.pick], e_ho = action_slice_[p.handover],
                e_pl = action_slice_[p.place];
      const int prev_pick = p.pick > 0 ? action_slice_[p.pick - 1] : 0;
      const int prev_ho = action_slice_[p.handover - 1];
      if (e_pick - 2 > prev_pick)
        approach("approach", e_pick - 2, p.crane_grasp, -1, scene_.X_WP_stock[p.part]);
      if (e_ho - 2 > prev_ho)
        approach("approach", e_ho - 2, p.mobile_grasp, p.crane_grasp, Pose::Identity());
      approach("retreat", e_ho + 1, p.crane_grasp, p.mobile_grasp, Pose::Identity());
      approach("retreat", e_pl + 1, p.mobile_grasp, -1, scene_.X_WP_target[p.part]);
    }
    // The retreat from the part the previous subgoal placed: at slice 1 the gripper, shifted
    // forward along its approach axis, is where it was at the start (a straight pull-back).
    if (start_.mobile_released && S >= 1) {
      const RobotInstance& mobile = scene_.robots[kMobile];
      RobotData data(scene_.model(kMobile));
      data.X_WB = mobile.X_WB;
      forwardKinematics(scene_.model(kMobile), data, start_.q_mobile);
      Objective& o = add(Type::kPoseEquality, Block::kEquality, "retreat mobile start @1", 6);
      o.slice = 1;
      o.lhs.tool_robot = kMobile;
      o.lhs.offset_H = options_.approach_distance * mobile.approach_H;
      o.rhs.X_W = data.X_WL[mobile.tool_frame];
      addSliceCols(o, 1, kMobile);
    }
  }
  if (kind_ == ProblemKind::kFull) {
    const auto zeroVelocity = [&](int t, int r, const std::string& why) {
      Objective& o =
          add(Type::kZeroVelocity, Block::kEquality,
              fmt::format("zero velocity {} {} @{}", robotName(r), why, t), scene_.model(r).nq);
      o.diagonal = true;
      o.slice = t;
      o.robot = r;
      addSliceCols(o, t, r);
      addSliceCols(o, t - 1, r);
    };
    for (int k = 0; k < static_cast<int>(skeleton_.size()); ++k) {
      const int t = action_slice_[k];
      const std::string why =
          fmt::format("{} {}", actionName(skeleton_[k].kind), partId(skeleton_[k].part));
      switch (skeleton_[k].kind) {
        case ActionKind::kPick:
          zeroVelocity(t, kCrane, why);
          break;
        case ActionKind::kHandover:
          zeroVelocity(t, kCrane, why);
          zeroVelocity(t, kMobile, why);
          break;
        case ActionKind::kPlace:
          zeroVelocity(t, kMobile, why);
          break;
        case ActionKind::kLiftUp:
          break;
      }
    }
  }
  for (int t = 1; t <= S; ++t) {
    for (int r = 0; r < kNumRobots; ++r) {
      const int nq = scene_.model(r).nq;
      if (kind_ == ProblemKind::kSequence) {
        Objective& o =
            add(Type::kCostStep, Block::kResidual, fmt::format("step {} @{}", robotName(r), t), nq);
        o.diagonal = true;
        o.slice = t;
        o.robot = r;
        o.weight = options_.step_weight;
        addSliceCols(o, t, r);
        addSliceCols(o, t - 1, r);
      } else {
        Objective& o = add(Type::kCostAcceleration, Block::kResidual,
                           fmt::format("acceleration {} @{}", robotName(r), t), nq);
        o.diagonal = true;
        o.slice = t;
        o.robot = r;
        o.weight = options_.acceleration_weight * std::pow(static_cast<double>(n), 1.5);
        addSliceCols(o, t, r);
        addSliceCols(o, t - 1, r);
        addSliceCols(o, t - 2, r);
        if (options_.velocity_limits) {
          Objective& v = add(Type::kVelocityLimit, Block::kInequality,
                             fmt::format("velocity limit {} @{}", robotName(r), t), 2 * nq);
          v.diagonal = true;
          v.slice = t;
          v.robot = r;
          addSliceCols(v, t, r);
          addSliceCols(v, t - 1, r);
        }
      }
    }
    collisionObjectives(t, 0);
    // Substeps of the first interval are skipped: slice 0 is given and may sit within margins.
    if (t > 1)
      for (int sub = 1; sub < substeps_; ++sub) collisionObjectives(t - 1, sub);
  }
}

void KomoProblem::finalise() {
  NlpStructure& s = structure_;
  int num_q = grasp_offset_;
  s.numVariables = num_q + 6 * numGrasps();
  int rows[3] = {0, 0, 0};
  for (Objective& o : objectives_) {
    JacobianPattern& pattern = o.block == Block::kResidual   ? s.residualJacobian
                               : o.block == Block::kEquality ? s.equalityJacobian
                                                             : s.inequalityJacobian;
    int& row = rows[static_cast<int>(o.block)];
    o.row0 = row;
    o.value0 = pattern.size();
    for (int r = 0; r < o.rows; ++r)
      for (const ColBlock& c : o.cols) {
        if (o.diagonal) {
          pattern.add(row + r, c.offset + r / (o.rows / c.size));
          continue;
        }
        for (int j = 0; j < c.size; ++j) pattern.add(row + r, c.offset + j);
      }
    row += o.rows;
    o.J.setZero(o.rows, o.num_cols);
    o.value.setZero(o.rows);
  }
  s.numResiduals = rows[0];
  s.numEqualities = rows[1];
  s.numInequalities = rows[2];
  checkStructure(s);

  bounds_.lower =
      Eigen::VectorXd::Constant(s.numVariables, -std::numeric_limits<double>::infinity());
  bounds_.upper =
      Eigen::VectorXd::Constant(s.numVariables, std::numeric_limits<double>::infinity());
  for (int t = 0; t < numSlices(); ++t)
    for (int r = 0; r < kNumRobots; ++r) {
      const int off = slices_[t].q_offset[r];
      if (!slices_[t].present[r] || off < 0) continue;
      const RobotModel& m = scene_.model(r);
      bounds_.lower.segment(off, m.nq) = m.q_lower;
      bounds_.upper.segment(off, m.nq) = m.q_upper;
      // Continuous joints: within one turn either way of the start (no motion needs more, and
      // interior-point solvers need finite boxes).
      for (int i = 0; i < m.nq; ++i)
        if (!std::isfinite(m.q_lower[i]) || !std::isfinite(m.q_upper[i])) {
          bounds_.lower[off + i] = std::max(m.q_lower[i], start_.q(r)[i] - 2 * M_PI);
          bounds_.upper[off + i] = std::min(m.q_upper[i], start_.q(r)[i] + 2 * M_PI);
        }
    }
  // Grasps: the part within its own size of the holder, the rotation within half a turn of the
  // nominal per axis.
  for (int g = 0; g < numGrasps(); ++g) {
    const ConvexPolytope& poly = scene_.polytope(grasps_[g].part);
    double radius = 0;
    for (const Vec3& v : poly.vertices) radius = std::max(radius, v.norm());
    const int off = graspOffset(g);
    bounds_.lower.segment<3>(off).setConstant(-(radius + 1.0));
    bounds_.upper.segment<3>(off).setConstant(radius + 1.0);
    bounds_.lower.segment<3>(off + 3).setConstant(-M_PI);
    bounds_.upper.segment<3>(off + 3).setConstant(M_PI);
  }
}

// ---------------------------------------------------------------------------------------------
// Reading and writing x

Eigen::Ref<const Eigen::VectorXd> KomoProblem::q(const Eigen::VectorXd& x, int slice,
                                                 int robot) const {
  const int off = slices_[slice].q_offset[robot];
  if (off < 0) return start_.q(robot);
  return x.segment(off, scene_.model(robot).nq);
}

Eigen::VectorXd KomoProblem::configuration(const Eigen::VectorXd& x, int slice, int robot) const {
  return q(x, slice, robot);
}

void KomoProblem::setConfiguration(Eigen::VectorXd& x, int slice, int robot,
                                   const Eigen::VectorXd& qv) const {
  const int off = slices_[slice].q_offset[robot];
  if (off >= 0) x.segment(off, qv.size()) = qv;
}

Pose KomoProblem::graspPose(const Eigen::VectorXd& x, int g) const {
  const int off = graspOffset(g);
  Pose X = Pose::Identity();
  X.translation() = x.segment<3>(off);
  X.linear() = grasps_[g].R0 * expSO3(x.segment<3>(off + 3));
  return X;
}

void KomoProblem::setGraspPose(Eigen::VectorXd& x, int g, const Pose& X_HP) const {
  const int off = graspOffset(g);
  x.segment<3>(off) = X_HP.translation();
  x.segment<3>(off + 3) = logSO3(grasps_[g].R0.transpose() * X_HP.linear());
}

void KomoProblem::fixGrasps(const Eigen::VectorXd& x) {
  for (int g = 0; g < numGrasps(); ++g) {
    const int off = graspOffset(g);
    bounds_.lower.segment<6>(off) = x.segment<6>(off);
    bounds_.upper.segment<6>(off) = x.segment<6>(off);
  }
}

void KomoProblem::recentreGrasps(Eigen::VectorXd& x) {
  for (int g = 0; g < numGrasps(); ++g) {
    const int off = graspOffset(g);
    grasps_[g].R0 = grasps_[g].R0 * expSO3(x.segment<3>(off + 3));
    x.segment<3>(off + 3).setZero();
  }
}

Pose KomoProblem::partPose(const Eigen::VectorXd& x, int slice, int i) const {
  const int part = schedule_[i].part;
  switch (slices_[slice].mode[i]) {
    case PartMode::kStock:
      return scene_.X_WP_stock[part];
    case PartMode::kPlaced:
      return scene_.X_WP_target[part];
    case PartMode::kHeldByCrane:
    case PartMode::kHeldByMobile: {
      const int g = slices_[slice].grasp[i];
      const int r = grasps_[g].robot;
      RobotData data(scene_.model(r));
      data.X_WB = scene_.robots[r].X_WB;
      forwardKinematics(scene_.model(r), data, q(x, slice, r));
      return data.X_WL[scene_.robots[r].tool_frame] * graspPose(x, g);
    }
  }
  return Pose::Identity();
}

// ---------------------------------------------------------------------------------------------
// Evaluation

void KomoProblem::computeKinematics(const Eigen::VectorXd& x) {
  for (int t = 0; t < numSlices(); ++t)
    for (int r = 0; r < kNumRobots; ++r) {
      if (!slices_[t].present[r]) continue;
      const RobotModel& model = scene_.model(r);
      forwardKinematics(model, data_[r][t], q(x, t, r));
      computeCollisionPoses(model, data_[r][t]);
    }
  for (int r = 0; r < kNumRobots; ++r)
    for (int k = 0; k < static_cast<int>(data_sub_[r].size()); ++k) {
      const RobotModel& model = scene_.model(r);
      const int t = k / (substeps_ - 1), sub = k % (substeps_ - 1) + 1;
      const double u = static_cast<double>(sub) / substeps_;
      q_sub_ = (1.0 - u) * q(x, t, r) + u * q(x, t + 1, r);
      forwardKinematics(model, data_sub_[r][k], q_sub_);
      computeCollisionPoses(model, data_sub_[r][k]);
    }
  for (int g = 0; g < numGrasps(); ++g) {
    const int off = graspOffset(g);
    const Vec3 w = x.segment<3>(off + 3);
    GraspState& s = grasp_state_[g];
    s.p_HP = x.segment<3>(off);
    s.R_HP = grasps_[g].R0 * expSO3(w);
    s.Jr = rightJacobianSO3(w);
  }
}

Pose KomoProblem::graspWorldPose(int slice, int g, int sub, const Vec3& offset_H) const {
  const int r = grasps_[g].robot;
  const Pose& X_WH = dataAt(r, slice, sub).X_WL[scene_.robots[r].tool_frame];
  Pose X = Pose::Identity();
  X.linear() = X_WH.linear() * grasp_state_[g].R_HP;
  X.translation() = X_WH.linear() * (grasp_state_[g].p_HP + offset_H) + X_WH.translation();
  return X;
}

KomoProblem::Carrier KomoProblem::graspCarrier(int slice, int g, int sub) const {
  const int r = grasps_[g].robot;
  return Carrier{r, scene_.robots[r].tool_frame, g, slice, sub};
}

KomoProblem::Carrier KomoProblem::heldCarrier(int slice, int sched, int sub) const {
  return graspCarrier(slice, slices_[slice].grasp[sched], sub);
}

// The margin factor of a relaxed pair from its rules at the two slices around a sample (0
// normal, 1 contact allowed, 2 skipped): 1 normal, 0 contact allowed, < 0 skipped. Between two
// slices it is interpolated linearly, so the tool approaches (and leaves) its contact at a
// steady pace instead of having to jump the whole margin in one step.
double KomoProblem::blendedFactor(char rule_a, char rule_b, int sub) const {
  const auto factor = [](char rule) { return rule == 2 ? -1.0 : rule == 1 ? 0.0 : 1.0; };
  const double a = factor(rule_a);
  if (sub == 0) return a;
  const double b = factor(rule_b);
  if (a < 0 && b < 0) return -1.0;
  const double u = static_cast<double>(sub) / substeps_;
  return (1.0 - u) * std::max(a, 0.0) + u * std::max(b, 0.0);
}

double KomoProblem::toolFactor(int slice, int sub, int sched, int robot) const {
  const char next = sub == 0 ? 0 : slices_[slice + 1].tool_rule[sched][robot];
  return blendedFactor(slices_[slice].tool_rule[sched][robot], next, sub);
}

double KomoProblem::groundFactor(int slice, int sub, int sched) const {
  const char next = sub == 0 ? 0 : slices_[slice + 1].ground_skip[sched];
  return blendedFactor(slices_[slice].ground_skip[sched], next, sub);
}

double KomoProblem::mobileToolTargetFactor(int slice, int sub) const {
  double f = 1.0;
  for (int i = 0; i < static_cast<int>(schedule_.size()); ++i)
    f = std::min(f, targetFactor(slice, sub, i));
  // The start of P_full: the gripper has just released the previous subgoal's last part and
  // still touches it, so its margin grows from 0 at the start to full at slice 1; after a
  // release it is 0 up to the retreat pose at slice 1 (between the placed neighbours) and full
  // from slice 2.
  if (kind_ == ProblemKind::kFull) {
    const double u = static_cast<double>(sub) / substeps_;
    const int ramp = start_.mobile_released ? 1 : 0;
    if (slice < ramp) f = 0.0;
    if (slice == ramp) f = std::min(f, u);
  }
  return f;
}

double KomoProblem::targetFactor(int slice, int sub, int sched) const {
  // near_target is rule 1 (contact allowed) where set, rule 0 elsewhere.
  const char next = sub == 0 ? 0 : slices_[slice + 1].near_target[sched];
  return blendedFactor(slices_[slice].near_target[sched], next, sub);
}

bool KomoProblem::staticPartAt(int slice, int sched, Pose& X_WP) const {
  const PartMode m = slices_[slice].mode[sched];
  if (m == PartMode::kStock) {
    X_WP = scene_.X_WP_stock[schedule_[sched].part];
    return true;
  }
  if (m == PartMode::kPlaced) {
    X_WP = scene_.X_WP_target[schedule_[sched].part];
    return true;
  }
  return false;
}

int KomoProblem::localCol(const Objective& o, int offset) const {
  int local = 0;
  for (const ColBlock& c : o.cols) {
    if (c.offset == offset) return local;
    local += c.size;
  }
  return -1;
}

void KomoProblem::addPointJacobian(Objective& o, int row0, const Coeff& C, const Carrier& c,
                                   const Vec3& p_W) {
  if (c.robot < 0) return;
  const int k = static_cast<int>(C.rows());
  const RobotData& data = dataAt(c.robot, c.slice, c.sub);
  const int off0 = slices_[c.slice].q_offset[c.robot];
  const int off1 = c.sub > 0 ? slices_[c.slice + 1].q_offset[c.robot] : -1;
  if (off0 >= 0 || off1 >= 0) {
    const RobotModel& model = scene_.model(c.robot);
    Eigen::MatrixXd& Jp = Jp_[c.robot];
    pointJacobian(model, data, c.frame, p_W, Jp);
    // A substep configuration is (1 - u) q(t) + u q(t + 1): its Jacobian splits accordingly.
    const double u = static_cast<double>(c.sub) / substeps_;
    if (off0 >= 0) o.J.block(row0, localCol(o, off0), k, model.nq) += (1.0 - u) * C.lazyProduct(Jp);
    if (off1 >= 0) o.J.block(row0, localCol(o, off1), k, model.nq) += u * C.lazyProduct(Jp);
  }
  if (c.grasp >= 0) {
    const int lg = localCol(o, graspOffset(c.grasp));
    const GraspState& s = grasp_state_[c.grasp];
    const Mat3& R_WH = data.X_WL[c.frame].linear();
    const Vec3& p_WH = data.X_WL[c.frame].translation();
    const Mat3 R_WP = R_WH * s.R_HP;
    const Vec3 p_WP = R_WH * (s.p_HP + c.offset_H) + p_WH;
    const Vec3 v = R_WP.transpose() * (p_W - p_WP);
    o.J.block(row0, lg, k, 3) += C.lazyProduct(R_WH);
    const Mat3 dw = -R_WP * skew(v) * s.Jr;
    o.J.block(row0, lg + 3, k, 3) += C.lazyProduct(dw);
  }
}

void KomoProblem::addRotationJacobian(Objective& o, int row0, const Coeff& C, const Carrier& c) {
  if (c.robot < 0) return;
  const int k = static_cast<int>(C.rows());
  const RobotData& data = dataAt(c.robot, c.slice, c.sub);
  const int off0 = slices_[c.slice].q_offset[c.robot];
  const int off1 = c.sub > 0 ? slices_[c.slice + 1].q_offset[c.robot] : -1;
  if (off0 >= 0 || off1 >= 0) {
    const RobotModel& model = scene_.model(c.robot);
    Eigen::MatrixXd& J6 = J6_[c.robot];
    frameJacobian(model, data, c.frame, J6);
    const double u = static_cast<double>(c.sub) / substeps_;
    if (off0 >= 0)
      o.J.block(row0, localCol(o, off0), k, model.nq) +=
          (1.0 - u) * C.lazyProduct(J6.bottomRows(3));
    if (off1 >= 0)
      o.J.block(row0, localCol(o, off1), k, model.nq) += u * C.lazyProduct(J6.bottomRows(3));
  }
  if (c.grasp >= 0) {
    const int lg = localCol(o, graspOffset(c.grasp));
    const GraspState& s = grasp_state_[c.grasp];
    const Mat3 R_WP = data.X_WL[c.frame].linear() * s.R_HP;
    const Mat3 dw = R_WP * s.Jr;
    o.J.block(row0, lg + 3, k, 3) += C.lazyProduct(dw);
  }
}

void KomoProblem::evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) {
  BAUSTELLE_NLP_ASSERT(x.size() == structure_.numVariables, "komo: x has the wrong size");
  computeKinematics(x);
  for (Objective& o : objectives_) {
    o.J.setZero();
    o.value.setZero();
    evaluateObjective(o, x);
    Eigen::VectorXd& values = o.block == Block::kResidual   ? out.residuals
                              : o.block == Block::kEquality ? out.equalities
                                                            : out.inequalities;
    Eigen::VectorXd& jac = o.block == Block::kResidual   ? out.residualJacobian
                           : o.block == Block::kEquality ? out.equalityJacobian
                                                         : out.inequalityJacobian;
    values.segment(o.row0, o.rows) = o.value;
    int k = o.value0;
    if (o.diagonal) {
      for (int r = 0; r < o.rows; ++r) {
        int local = 0;
        for (const ColBlock& c : o.cols) {
          jac[k++] = o.J(r, local + r / (o.rows / c.size));
          local += c.size;
        }
      }
      continue;
    }
    for (int r = 0; r < o.rows; ++r)
      for (int c = 0; c < o.num_cols; ++c) jac[k++] = o.J(r, c);
  }
}

void KomoProblem::evaluateObjective(Objective& o, const Eigen::VectorXd& x) {
  switch (o.type) {
    case Type::kCostStep:
      evalStep(o, x);
      break;
    case Type::kCostAcceleration:
      evalAcceleration(o, x);
      break;
    case Type::kCostPose:
      evalPoseCost(o, x);
      break;
    case Type::kTouch:
      evalTouch(o);
      break;
    case Type::kTouchFace:
      evalTouchFace(o);
      break;
    case Type::kTouchFaceInside:
      evalTouchFaceInside(o);
      break;
    case Type::kPoseEquality:
      evalPoseEquality(o);
      break;
    case Type::kZeroVelocity:
      evalZeroVelocity(o, x);
      break;
    case Type::kAbove:
      evalAbove(o);
      break;
    case Type::kFootprint:
      evalFootprint(o);
      break;
    case Type::kCollisionStatic:
      evalCollisionStatic(o);
      break;
    case Type::kCollisionCross:
      evalCollisionCross(o);
      break;
    case Type::kVelocityLimit:
      evalVelocityLimit(o, x);
      break;
  }
}

void KomoProblem::evalStep(Objective& o, const Eigen::VectorXd& x) {
  const int t = o.slice, r = o.robot, nq = scene_.model(r).nq;
  o.value = o.weight * (q(x, t, r) - q(x, t - 1, r));
  const int a = localCol(o, slices_[t].q_offset[r]);
  if (a >= 0) o.J.block(0, a, nq, nq).diagonal().setConstant(o.weight);
  if (t - 1 >= 0 && slices_[t - 1].q_offset[r] >= 0) {
    const int b = localCol(o, slices_[t - 1].q_offset[r]);
    o.J.block(0, b, nq, nq).diagonal().setConstant(-o.weight);
  }
}

void KomoProblem::evalAcceleration(Objective& o, const Eigen::VectorXd& x) {
  const int t = o.slice, r = o.robot, nq = scene_.model(r).nq;
  const int t2 = std::max(t - 2, 0);  // slice -1 is the start at rest
  o.value = o.weight * (q(x, t, r) - 2.0 * q(x, t - 1, r) + q(x, t2, r));
  const double coeff[3] = {1.0, -2.0, 1.0};
  const int slice[3] = {t, t - 1, t - 2};
  for (int i = 0; i < 3; ++i) {
    if (slice[i] < 0 || slices_[slice[i]].q_offset[r] < 0) continue;
    const int c = localCol(o, slices_[slice[i]].q_offset[r]);
    o.J.block(0, c, nq, nq).diagonal().array() += o.weight * coeff[i];
  }
}

void KomoProblem::evalPoseCost(Objective& o, const Eigen::VectorXd& x) {
  const int t = o.slice, r = o.robot, nq = scene_.model(r).nq;
  o.value = o.weight * (q(x, t, r) - start_.q(r));
  o.J.block(0, localCol(o, slices_[t].q_offset[r]), nq, nq).diagonal().setConstant(o.weight);
}

void KomoProblem::evalZeroVelocity(Objective& o, const Eigen::VectorXd& x) {
  const int t = o.slice, r = o.robot, nq = scene_.model(r).nq;
  o.value = q(x, t, r) - q(x, t - 1, r);
  const int a = localCol(o, slices_[t].q_offset[r]);
  if (a >= 0) o.J.block(0, a, nq, nq).diagonal().setConstant(1.0);
  if (slices_[t - 1].q_offset[r] >= 0) {
    const int b = localCol(o, slices_[t - 1].q_offset[r]);
    o.J.block(0, b, nq, nq).diagonal().setConstant(-1.0);
  }
}

void KomoProblem::evalVelocityLimit(Objective& o, const Eigen::VectorXd& x) {
  const int t = o.slice, r = o.robot, nq = scene_.model(r).nq;
  const double dt = slices_[t].time - slices_[t - 1].time;
  const Eigen::VectorXd& vmax = scene_.model(r).velocity_limit;
  const int a = localCol(o, slices_[t].q_offset[r]);
  const int b = slices_[t - 1].q_offset[r] >= 0 ? localCol(o, slices_[t - 1].q_offset[r]) : -1;
  for (int j = 0; j < nq; ++j) {
    const double v = (q(x, t, r)[j] - q(x, t - 1, r)[j]) / dt;
    const double limit = std::isfinite(vmax[j]) ? vmax[j] : 1e6;
    o.value[2 * j] = v - limit;
    o.value[2 * j + 1] = -v - limit;
    o.J(2 * j, a + j) = 1.0 / dt;
    o.J(2 * j + 1, a + j) = -1.0 / dt;
    if (b >= 0) {
      o.J(2 * j, b + j) = -1.0 / dt;
      o.J(2 * j + 1, b + j) = 1.0 / dt;
    }
  }
}

void KomoProblem::evalTouch(Objective& o) {
  const int g = o.grasp, r = grasps_[g].robot;
  const RobotInstance& robot = scene_.robots[r];
  const GraspState& s = grasp_state_[g];
  Pose X_HP = Pose::Identity();
  X_HP.linear() = s.R_HP;
  X_HP.translation() = s.p_HP;
  const SignedDistance d =
      signedDistance(scene_.model(r).bodies[robot.tool_body].shape, robot.X_HS_tool,
                     scene_.part_shape[grasps_[g].part], X_HP);
  o.value[0] = d.distance;
  // The part's witness point moves with the grasp: d(distance) = n . d(p_b).
  const Vec3 v = s.R_HP.transpose() * (d.p_Wb - s.p_HP);
  o.J.block<1, 3>(0, 0) = d.normal_W.transpose();
  o.J.block<1, 3>(0, 3) = -(d.normal_W.transpose() * s.R_HP * skew(v)) * s.Jr;
}

// Face contact in H: the face plane through c_H = p_HP + R_HP c with normal n_H = R_HP n must
// contain H's origin (-n_H . c_H = 0) and n_H must be H's z axis (its x, y components vanish).
// For a vector a fixed in P, d(R_HP a)/dw = -R_HP [a]x J_r.
void KomoProblem::evalTouchFace(Objective& o) {
  const GraspState& s = grasp_state_[o.grasp];
  const Vec3 n_H = s.R_HP * o.face_n;
  const Mat3 dn = -s.R_HP * skew(o.face_n) * s.Jr;
  o.value[0] = -n_H.dot(s.p_HP) - o.face_n.dot(o.face_c);
  o.J.block<1, 3>(0, 0) = -n_H.transpose();
  o.J.block<1, 3>(0, 3) = -s.p_HP.transpose() * dn;
  o.value[1] = n_H.x();
  o.value[2] = n_H.y();
  o.J.block<1, 3>(1, 3) = dn.row(0);
  o.J.block<1, 3>(2, 3) = dn.row(1);
}

// H's origin inside the face: m_k . p_PH <= m_k . v_k - inset = b_k for every edge k (m_k its
// in-plane outward normal), with p_PH = -R_HP^T p_HP, i.e. -(R_HP m_k) . p_HP - b_k <= 0.
void KomoProblem::evalTouchFaceInside(Objective& o) {
  const GraspState& s = grasp_state_[o.grasp];
  for (int k = 0; k < o.rows; ++k) {
    const Vec3 m_H = s.R_HP * o.edge_m[k];
    const Mat3 dm = -s.R_HP * skew(o.edge_m[k]) * s.Jr;
    o.value[k] = -m_H.dot(s.p_HP) - o.edge_b[k];
    o.J.block<1, 3>(k, 0) = -m_H.transpose();
    o.J.block<1, 3>(k, 3) = -s.p_HP.transpose() * dm;
  }
}

void KomoProblem::evalPoseEquality(Objective& o) {
  const int t = o.slice;
  const auto side = [&](const PoseSide& ps, Pose& X, Carrier& c) {
    if (ps.grasp >= 0) {
      X = graspWorldPose(t, ps.grasp, 0, ps.offset_H);
      c = graspCarrier(t, ps.grasp);
      c.offset_H = ps.offset_H;
    } else if (ps.tool_robot >= 0) {
      const int r = ps.tool_robot, frame = scene_.robots[r].tool_frame;
      const Pose& X_WH = dataAt(r, t, 0).X_WL[frame];
      X = X_WH;
      X.translation() += X_WH.linear() * ps.offset_H;
      c = Carrier{r, frame, -1, t, 0, ps.offset_H};
    } else {
      X = ps.X_W;
      c = Carrier{};
    }
  };
  Pose X_a, X_b;
  Carrier c_a, c_b;
  side(o.lhs, X_a, c_a);
  side(o.rhs, X_b, c_b);
  o.value.head<3>() = X_a.translation() - X_b.translation();
  o.value.tail<3>() = rotationError(X_a.linear(), X_b.linear());
  const Coeff I = Mat3::Identity();
  const Coeff minusI = -Mat3::Identity();
  addPointJacobian(o, 0, I, c_a, X_a.translation());
  addPointJacobian(o, 0, minusI, c_b, X_b.translation());
  const Mat3 D = rotationErrorJacobian(X_a.linear(), X_b.linear());
  const Coeff Dc = D, minusD = -D;
  addRotationJacobian(o, 3, Dc, c_a);
  addRotationJacobian(o, 3, minusD, c_b);
}

void KomoProblem::evalAbove(Objective& o) {
  const Pose X_WP = graspWorldPose(o.slice, o.grasp);
  const Carrier c = graspCarrier(o.slice, o.grasp);
  const ConvexPolytope& poly = scene_.polytope(grasps_[o.grasp].part);
  Coeff down(1, 3);
  down << 0, 0, -1;
  for (int i = 0; i < o.rows; ++i) {
    const Vec3 p = X_WP * poly.vertices[i];
    o.value[i] = o.z_ref + o.margin - p.z();
    addPointJacobian(o, i, down, c, p);
  }
}

void KomoProblem::evalFootprint(Objective& o) {
  const Pose X_WP = graspWorldPose(o.slice, o.grasp);
  const Carrier c = graspCarrier(o.slice, o.grasp);
  const Vec3 p = X_WP * scene_.p_PCentroid[grasps_[o.grasp].part];
  for (int i = 0; i < o.rows; ++i) {
    const Eigen::Vector3d& h = o.halfplanes[i];
    o.value[i] = h.x() * p.x() + h.y() * p.y() - h.z();
    Coeff a(1, 3);
    a << h.x(), h.y(), 0.0;
    addPointJacobian(o, i, a, c, p);
  }
}

void KomoProblem::accumulatePair(Objective& o, double& g, const SignedDistance& d, double margin,
                                 const Carrier& a, const Carrier& b, const std::string* name_a,
                                 const std::string* name_b, double& worst) {
  if (d.distance >= margin) return;
  g += margin - d.distance;
  // g = margin - d, d = n . (p_b - p_a) to first order: dg = n . dp_a - n . dp_b.
  const Coeff n = d.normal_W.transpose();
  const Coeff minus_n = -d.normal_W.transpose();
  addPointJacobian(o, 0, n, a, d.p_Wa);
  addPointJacobian(o, 0, minus_n, b, d.p_Wb);
  if (diagnose_ && margin - d.distance > worst) {
    worst = margin - d.distance;
    o.worst = fmt::format("{} vs {}: d = {:.4f} m", name_a ? *name_a : "?", name_b ? *name_b : "?",
                          d.distance);
  }
}

void KomoProblem::evalCollisionStatic(Objective& o) {
  const int t = o.slice;
  const int ns = static_cast<int>(schedule_.size());
  double g = 0.0, worst = 0.0;
  o.worst.clear();
  const Carrier none{};
  // One moving entity against the static world: BVH statics, scheduled parts at rest, ground.
  const auto againstStatic = [&](const Shape& shape, const Pose& X, const Carrier& c, double margin,
                                 int tool_robot, int self_sched, bool ground, double ground_margin,
                                 const std::string* name) {
    const Aabb box = inflated(boundingBox(shape, X), margin);
    // The static world by the collision layer: every pair closer than the margin.
    moving_[0].shape = shape;
    moving_[0].X_WO = X;
    moving_[0].owner = c.grasp >= 0 ? -1 : robotOwner(c.robot);
    CollisionQueryOptions query;
    query.margin = margin;
    query.moving_pairs = false;
    query.ground = false;
    collisionPairs(scene_.collision, moving_, scene_.allowed, query, collision_workspace_, pairs_);
    for (const CollisionPair& pair : pairs_)
      accumulatePair(o, g, pair.sd, margin, c, none, name, &scene_.statics[pair.id_b].name, worst);
    for (int i = 0; i < ns; ++i) {
      if (i == self_sched) continue;
      Pose X_WP;
      if (!staticPartAt(t, i, X_WP)) continue;
      double m = margin;
      if (tool_robot >= 0) {
        const double factor = toolFactor(t, o.sub, i, tool_robot);
        if (factor < 0) continue;
        m *= factor;
      }
      const Shape& ps = scene_.part_shape[schedule_[i].part];
      if (!inflated(boundingBox(ps, X_WP), m).overlaps(box)) continue;
      accumulatePair(o, g, signedDistance(shape, X, ps, X_WP), m, c, none, name,
                     &scene_.design->parts[schedule_[i].part].id, worst);
    }
    if (ground)
      accumulatePair(o, g, groundDistance(shape, X), ground_margin, c, none, name, &ground_name_,
                     worst);
  };
  if (o.grasp < 0) {
    const int r = o.robot;
    const RobotInstance& robot = scene_.robots[r];
    const RobotModel& model = scene_.model(r);
    const RobotData& data = dataAt(r, t, o.sub);
    for (const int b : robot.moving_bodies) {
      const Carrier c{r, model.bodies[b].link, -1, t, o.sub};
      // The gripper placing a part reaches between its placed neighbours: margin 0 there.
      const double m = r == kMobile && robot.is_tool_body[b]
                           ? options_.robot_margin * mobileToolTargetFactor(t, o.sub)
                           : options_.robot_margin;
      againstStatic(model.bodies[b].shape, data.X_WS[b], c, m, robot.is_tool_body[b] ? r : -1, -1,
                    !robot.ground_contact[b], options_.robot_margin, &body_names_[r][b]);
    }
  } else {
    const int i = o.sched;
    const Pose X_WP = graspWorldPose(t, o.grasp, o.sub);
    const double ground = groundFactor(t, o.sub, i);
    const double margin = options_.part_margin * targetFactor(t, o.sub, i);
    againstStatic(scene_.part_shape[schedule_[i].part], X_WP, heldCarrier(t, i, o.sub), margin, -1,
                  i, ground >= 0, ground * margin, &part_names_[i]);
  }
  o.value[0] = g;
}

void KomoProblem::evalCollisionCross(Objective& o) {
  const int t = o.slice;
  const SliceInfo& s = slices_[t];
  const int ns = static_cast<int>(schedule_.size());
  double g = 0.0, worst = 0.0;
  o.worst.clear();
  const double m_robot = options_.robot_margin, m_part = options_.part_margin;
  if (s.present[kCrane] && s.present[kMobile]) {
    const RobotModel& mc = scene_.model(kCrane);
    const RobotModel& mm = scene_.model(kMobile);
    const RobotData& dc = dataAt(kCrane, t, o.sub);
    const RobotData& dm = dataAt(kMobile, t, o.sub);
    for (const int a : scene_.robots[kCrane].moving_bodies) {
      const Aabb box_a = inflated(boundingBox(mc.bodies[a].shape, dc.X_WS[a]), m_robot);
      for (const int b : scene_.robots[kMobile].moving_bodies) {
        if (!box_a.overlaps(boundingBox(mm.bodies[b].shape, dm.X_WS[b]))) continue;
        accumulatePair(
            o, g, signedDistance(mc.bodies[a].shape, dc.X_WS[a], mm.bodies[b].shape, dm.X_WS[b]),
            m_robot, Carrier{kCrane, mc.bodies[a].link, -1, t, o.sub},
            Carrier{kMobile, mm.bodies[b].link, -1, t, o.sub}, &body_names_[kCrane][a],
            &body_names_[kMobile][b], worst);
      }
    }
  }
  for (int i = 0; i < ns; ++i) {
    if (s.grasp[i] < 0) continue;
    const Pose X_i = graspWorldPose(t, s.grasp[i], o.sub);
    const Shape& shape_i = scene_.part_shape[schedule_[i].part];
    const Carrier c_i = heldCarrier(t, i, o.sub);
    const Aabb box_i = boundingBox(shape_i, X_i);
    for (int r = 0; r < kNumRobots; ++r) {
      if (!s.present[r]) continue;
      const RobotInstance& robot = scene_.robots[r];
      const RobotModel& model = scene_.model(r);
      const RobotData& data = dataAt(r, t, o.sub);
      for (const int b : robot.moving_bodies) {
        double m = m_robot;
        if (robot.is_tool_body[b]) {
          const double factor = toolFactor(t, o.sub, i, r);
          if (factor < 0) continue;
          m *= factor;
        }
        if (!inflated(box_i, m).overlaps(boundingBox(model.bodies[b].shape, data.X_WS[b])))
          continue;
        accumulatePair(o, g, signedDistance(shape_i, X_i, model.bodies[b].shape, data.X_WS[b]), m,
                       c_i, Carrier{r, model.bodies[b].link, -1, t, o.sub}, &part_names_[i],
                       &body_names_[r][b], worst);
      }
    }
    for (int j = i + 1; j < ns; ++j) {
      if (s.grasp[j] < 0) continue;
      const Pose X_j = graspWorldPose(t, s.grasp[j], o.sub);
      const Shape& shape_j = scene_.part_shape[schedule_[j].part];
      if (!inflated(box_i, m_part).overlaps(boundingBox(shape_j, X_j))) continue;
      accumulatePair(o, g, signedDistance(shape_i, X_i, shape_j, X_j), m_part, c_i,
                     heldCarrier(t, j, o.sub), &part_names_[i], &part_names_[j], worst);
    }
  }
  o.value[0] = g;
}

std::vector<KomoProblem::ObjectiveRows> KomoProblem::objectiveRows() const {
  std::vector<ObjectiveRows> out;
  for (const Objective& o : objectives_)
    out.push_back({o.name, static_cast<int>(o.block), o.row0, o.rows});
  return out;
}

std::vector<KomoProblem::Violation> KomoProblem::violations(const Eigen::VectorXd& x,
                                                            double tolerance) {
  NlpEvaluation e;
  e.resize(structure_);
  diagnose_ = true;
  evaluate(x, e);
  diagnose_ = false;
  std::vector<Violation> out;
  for (const Objective& o : objectives_) {
    if (o.block == Block::kResidual) continue;
    const double v = o.block == Block::kEquality ? o.value.cwiseAbs().maxCoeff()
                                                 : std::max(0.0, o.value.maxCoeff());
    if (v <= tolerance) continue;
    out.push_back({o.worst.empty() ? o.name : o.name + " (" + o.worst + ")", v});
  }
  std::sort(out.begin(), out.end(),
            [](const Violation& a, const Violation& b) { return a.value > b.value; });
  return out;
}

}  // namespace baustelle::komo
