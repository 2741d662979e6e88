#pragma once
// The URDF loader: parses a URDF through urdfdom into an immutable RobotModel.
//
// Supported: joints of type revolute, continuous, prismatic and fixed; <limit> (lower and upper
// required for revolute and prismatic joints, lower <= upper, finite; effort and velocity required
// by urdfdom); <collision> geometry <box>, <cylinder>, <sphere>, <mesh> (OBJ or STL, taken as the
// convex hull of its vertices times its scale; the filename is absolute, relative to the URDF's
// folder, or file://) and the extension <capsule radius="r" length="l"/> (as in SDFormat: l is the
// distance between the sphere centres, along z). <visual> and <inertial> are ignored (a <capsule>
// in a <visual> is accepted). Collision exclusions: <disable_collisions link1=".." link2=".."/>
// (SRDF syntax) and <disable_ground_collision link=".."/> as children of <robot>. Not supported
// (InputError): floating and planar joints, <mimic>, package:// mesh paths, a link with two
// parents, links not connected to the single root.
//
// Every problem throws baustelle::InputError (design/error.hpp) with the file, the element
// (e.g. "joint 'crane_slew' (line 31)") and the problem.

#include <string>

#include "robot/model.hpp"

namespace baustelle {

/// Loads the URDF file at path. Mesh filenames resolve relative to the file's folder.
RobotModel loadUrdf(const std::string& path);

/// Loads a URDF from memory. source names it in errors and RobotModel::source; relative mesh
/// filenames resolve against mesh_dir (the working directory when empty).
RobotModel loadUrdfString(const std::string& xml, const std::string& source = "<string>",
                          const std::string& mesh_dir = "");

}  // namespace baustelle
