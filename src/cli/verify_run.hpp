#pragma once
// The flags of `baustelle verify` and `baustelle export` but the plan, for the CLI and the Python
// module alike (its verify() and Plan.export_frames() keyword arguments are these flags).

#include <CLI/CLI.hpp>

#include <array>
#include <string>

#include "verify/frames.hpp"
#include "verify/verify.hpp"

namespace baustelle::cli {

/// The options of `baustelle verify` (docs/verify.md), as its flags fill them.
struct VerifyArgs {
  std::string design, json;
  bool partial = false;
  bool no_stability = false;
  bool quiet = false;
  double angle_deg = 0.1, max_angle_step_deg = 0.5;
  std::array<double, 2> robustness_error = {5.0, 0.2};  // mm, degree
  verify::VerifyOptions options;
};

/// Adds every flag of `baustelle verify` (not the plan argument) to cmd, storing into a.
void addVerifyArgs(CLI::App* cmd, VerifyArgs& a);
/// The verifier's options of a (units converted).
verify::VerifyOptions verifyOptions(const VerifyArgs& a);

/// The options of `baustelle export` but the plan. The frames are compact by default (every
/// 4th sample, only moving shapes' poses: the pavilion's export is tens of MB, not 1.6 GB);
/// `--stride 1 --all-poses` gives the full form, FramesOptions' own defaults.
struct ExportArgs {
  std::string design, frames;
  int stride = 4;
  bool only_moving = false;  ///< --only-moving: the default, accepted for scripts that give it
  bool all_poses = false;
  verify::FramesOptions framesOptions() const { return {stride, !all_poses}; }
};
/// Adds --design, --stride, --only-moving, --all-poses to cmd (the CLI adds --frames, required).
void addExportArgs(CLI::App* cmd, ExportArgs& a);

}  // namespace baustelle::cli
