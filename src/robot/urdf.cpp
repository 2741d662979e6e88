#include "robot/urdf.hpp"

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "geometry/convex.hpp"
#include "robot/mesh.hpp"

namespace baustelle {

namespace {

// What the XML pass learns before urdfdom runs: document order, line numbers and the capsules
// (urdfdom knows no <capsule>; it sees a <cylinder> in its place).
struct JointXml {
  std::string name, type, parent, child;
  int line = 0;
};
struct CapsuleXml {
  double radius = 0, length = 0;
};
struct UrdfXml {
  std::vector<std::string> link_names;  // document order
  std::map<std::string, int> link_line;
  std::vector<JointXml> joints;                                     // document order
  std::map<std::pair<std::string, int>, CapsuleXml> capsules;       // (link, collision index)
  std::vector<std::pair<std::string, std::string>> disabled_pairs;  // <disable_collisions>
  std::vector<std::string> ground_links;                            // <disable_ground_collision>
  std::string rewritten;  // the document as urdfdom should see it
};

std::string linkWhere(const std::string& name, int line) {
  return fmt::format("link '{}' (line {})", name, line);
}
std::string jointWhere(const std::string& name, int line) {
  return fmt::format("joint '{}' (line {})", name, line);
}

// A finite number from an attribute, or an InputError naming it.
double parseNumber(const char* text, const std::string& file, const std::string& where,
                   const std::string& attribute) {
  if (text == nullptr)
    throw InputError(file, where, fmt::format("missing attribute '{}'", attribute));
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text, &end);
  while (end != nullptr && std::isspace(static_cast<unsigned char>(*end))) ++end;
  if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    throw InputError(
        file, where,
        fmt::format("attribute '{}' = \"{}\" is not a finite number", attribute, text));
  }
  return value;
}

// <capsule> -> <cylinder> with the same attributes, remembering the capsule by collision index.
void rewriteCapsules(TiXmlElement* link, const std::string& link_name, const std::string& file,
                     UrdfXml& out) {
  for (const char* kind : {"collision", "visual"}) {
    int index = 0;
    for (TiXmlElement* element = link->FirstChildElement(kind); element != nullptr;
         element = element->NextSiblingElement(kind), ++index) {
      TiXmlElement* geometry = element->FirstChildElement("geometry");
      if (geometry == nullptr) continue;  // urdfdom reports it
      TiXmlElement* capsule = geometry->FirstChildElement("capsule");
      if (capsule == nullptr) continue;
      const std::string where =
          fmt::format("link '{}' <{}> <capsule> (line {})", link_name, kind, capsule->Row());
      CapsuleXml c;
      c.radius = parseNumber(capsule->Attribute("radius"), file, where, "radius");
      c.length = parseNumber(capsule->Attribute("length"), file, where, "length");
      if (c.radius <= 0 || c.length < 0) {
        throw InputError(file, where, "a capsule needs radius > 0 and length >= 0");
      }
      TiXmlElement cylinder("cylinder");
      cylinder.SetDoubleAttribute("radius", c.radius);
      // urdfdom rejects nothing here, but keep the stand-in a valid cylinder.
      cylinder.SetDoubleAttribute("length", std::max(c.length, 1e-9));
      geometry->ReplaceChild(capsule, cylinder);
      if (std::string(kind) == "collision") out.capsules[{link_name, index}] = c;
    }
  }
}

void checkJointLimits(TiXmlElement* joint, const JointXml& j, const std::string& file) {
  const std::string where = jointWhere(j.name, j.line);
  TiXmlElement* limit = joint->FirstChildElement("limit");
  const bool bounded = j.type == "revolute" || j.type == "prismatic";
  if (limit == nullptr) {
    if (bounded) {
      throw InputError(file, where,
                       fmt::format("a {} joint needs <limit lower=.. upper=.. effort=.. "
                                   "velocity=..>",
                                   j.type));
    }
    return;
  }
  if (j.type == "fixed") return;
  if (bounded) {
    const double lower = parseNumber(limit->Attribute("lower"), file, where + " <limit>", "lower");
    const double upper = parseNumber(limit->Attribute("upper"), file, where + " <limit>", "upper");
    if (lower > upper) {
      throw InputError(file, where,
                       fmt::format("<limit> lower = {} is above upper = {}", lower, upper));
    }
    if (std::max(std::abs(lower), std::abs(upper)) > limits::kMaxLength)
      throw InputError(file, where,
                       fmt::format("<limit> [{}, {}] is beyond +-{:g} (m or rad)", lower, upper,
                                   limits::kMaxLength));
  }
  const double effort = parseNumber(limit->Attribute("effort"), file, where + " <limit>", "effort");
  if (effort < 0)
    throw InputError(file, where, fmt::format("<limit> effort = {} is negative", effort));
  // The planner retimes every motion to the velocity limits and the verifier divides by them:
  // a joint that may not move at all is a mistake in the file, not a limit.
  const double velocity =
      parseNumber(limit->Attribute("velocity"), file, where + " <limit>", "velocity");
  if (!(velocity > 0))
    throw InputError(file, where,
                     fmt::format("<limit> velocity = {} must be > 0 (a joint that cannot move is "
                                 "a fixed joint)",
                                 velocity));
}

// Origins, sizes and mesh vertices: finite and within limits::kMaxLength (10 km), so that no
// transform of a robot overflows.
void requireLength(double value, const std::string& file, const std::string& where,
                   const char* what) {
  if (!(std::abs(value) <= limits::kMaxLength))
    throw InputError(file, where,
                     fmt::format("{} = {} is not a finite length within +-{:g} m", what, value,
                                 limits::kMaxLength));
}
void requirePose(const Pose& X, const std::string& file, const std::string& where) {
  for (int i = 0; i < 3; ++i) requireLength(X.translation()[i], file, where, "<origin xyz>");
  if (!X.linear().allFinite()) throw InputError(file, where, "<origin rpy> is not finite");
}

// The checks urdfdom does not do (or reports without naming the element), and the capsules.
UrdfXml readUrdfXml(const std::string& xml, const std::string& file) {
  // Names go into plan files (JSON); TinyXML and urdfdom recurse once per element level.
  requireUtf8(xml, file);
  requireXmlNesting(xml, file, limits::kMaxNesting);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    // TinyXML knows no row for errors at the end of the input (an unclosed element).
    throw InputError(file,
                     doc.ErrorRow() > 0 ? fmt::format("line {}", doc.ErrorRow()) : "end of input",
                     fmt::format("not well-formed XML: {}", doc.ErrorDesc()));
  }
  TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    throw InputError(
        file, robot ? fmt::format("line {}", robot->Row()) : "",
        fmt::format("the root element must be <robot>, found <{}>", robot ? robot->Value() : ""));
  }
  if (robot->Attribute("name") == nullptr) {
    throw InputError(file, fmt::format("<robot> (line {})", robot->Row()),
                     "missing attribute 'name'");
  }
  UrdfXml out;
  for (TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const char* name = link->Attribute("name");
    if (name == nullptr || *name == '\0') {
      throw InputError(file, fmt::format("<link> (line {})", link->Row()),
                       "missing attribute 'name'");
    }
    if (out.link_line.count(name)) {
      throw InputError(file, linkWhere(name, link->Row()),
                       fmt::format("duplicate link name (first at line {})", out.link_line[name]));
    }
    out.link_names.push_back(name);
    out.link_line[name] = link->Row();
    rewriteCapsules(link, name, file, out);
  }
  if (out.link_names.empty()) throw InputError(file, "<robot>", "the robot has no <link>");
  // Collision exclusions (SRDF's element, accepted in the URDF; urdfdom ignores both).
  const auto knownLink = [&](TiXmlElement* element, const char* attribute) {
    const char* link = element->Attribute(attribute);
    const std::string where = fmt::format("<{}> (line {})", element->Value(), element->Row());
    if (link == nullptr)
      throw InputError(file, where, fmt::format("missing attribute '{}'", attribute));
    if (!out.link_line.count(link)) {
      throw InputError(file, where, fmt::format("link '{}' is not defined", link));
    }
    return std::string(link);
  };
  for (TiXmlElement* e = robot->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    out.disabled_pairs.emplace_back(knownLink(e, "link1"), knownLink(e, "link2"));
  }
  for (TiXmlElement* e = robot->FirstChildElement("disable_ground_collision"); e != nullptr;
       e = e->NextSiblingElement("disable_ground_collision")) {
    out.ground_links.push_back(knownLink(e, "link"));
  }

  std::map<std::string, int> joint_line;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint name
  for (TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    JointXml j;
    j.line = joint->Row();
    const char* name = joint->Attribute("name");
    if (name == nullptr || *name == '\0') {
      throw InputError(file, fmt::format("<joint> (line {})", j.line), "missing attribute 'name'");
    }
    j.name = name;
    const std::string where = jointWhere(j.name, j.line);
    if (joint_line.count(j.name)) {
      throw InputError(file, where,
                       fmt::format("duplicate joint name (first at line {})", joint_line[j.name]));
    }
    joint_line[j.name] = j.line;
    const char* type = joint->Attribute("type");
    if (type == nullptr) throw InputError(file, where, "missing attribute 'type'");
    j.type = type;
    if (j.type == "floating" || j.type == "planar") {
      throw InputError(file, where,
                       fmt::format("joint type '{}' is not supported (use revolute, continuous, "
                                   "prismatic or fixed)",
                                   j.type));
    }
    if (j.type != "revolute" && j.type != "continuous" && j.type != "prismatic" &&
        j.type != "fixed") {
      throw InputError(file, where,
                       fmt::format("unknown joint type '{}' (use revolute, continuous, prismatic "
                                   "or fixed)",
                                   j.type));
    }
    for (const char* role : {"parent", "child"}) {
      TiXmlElement* element = joint->FirstChildElement(role);
      const char* link = element ? element->Attribute("link") : nullptr;
      if (link == nullptr || *link == '\0') {
        throw InputError(file, where, fmt::format("missing <{} link=\"...\"/>", role));
      }
      if (!out.link_line.count(link)) {
        throw InputError(file, where, fmt::format("{} link '{}' is not defined", role, link));
      }
      (std::string(role) == "parent" ? j.parent : j.child) = link;
    }
    if (j.parent == j.child) {
      throw InputError(file, where, fmt::format("link '{}' is its own parent", j.child));
    }
    if (joint->FirstChildElement("mimic") != nullptr) {
      throw InputError(file, where, "<mimic> joints are not supported");
    }
    if (TiXmlElement* axis = joint->FirstChildElement("axis");
        axis != nullptr && j.type != "fixed") {
      std::istringstream in(axis->Attribute("xyz") ? axis->Attribute("xyz") : "");
      Vec3 a;
      std::string rest;
      if (!(in >> a.x() >> a.y() >> a.z()) || (in >> rest) || !a.allFinite() || a.norm() < 1e-12) {
        throw InputError(file, where, "<axis xyz> must be three numbers, not all zero");
      }
    }
    checkJointLimits(joint, j, file);
    if (auto it = parent_joint_of.find(j.child); it != parent_joint_of.end()) {
      throw InputError(file, where,
                       fmt::format("link '{}' already has the parent joint '{}' (a URDF is a tree)",
                                   j.child, it->second));
    }
    parent_joint_of[j.child] = j.name;
    out.joints.push_back(j);
  }

  std::vector<std::string> roots;
  for (const std::string& link : out.link_names) {
    if (!parent_joint_of.count(link)) roots.push_back(link);
  }
  if (roots.empty()) throw InputError(file, "<robot>", "no root link: the joints form a cycle");
  if (roots.size() > 1) {
    throw InputError(file, linkWhere(roots[1], out.link_line[roots[1]]),
                     fmt::format("a second root link besides '{}': every link but one needs a "
                                 "parent joint",
                                 roots[0]));
  }
  // Links on a cycle have parents but no path from the root. Caught here, before urdfdom, whose
  // parent/child shared pointers would leak around the cycle.
  std::map<std::string, std::vector<std::string>> children;
  for (const JointXml& j : out.joints) children[j.parent].push_back(j.child);
  std::map<std::string, bool> reached = {{roots[0], true}};
  std::vector<std::string> stack = {roots[0]};
  while (!stack.empty()) {
    const std::string link = stack.back();
    stack.pop_back();
    for (const std::string& child : children[link]) {
      if (!reached[child]) {
        reached[child] = true;
        stack.push_back(child);
      }
    }
  }
  for (const std::string& link : out.link_names) {
    if (!reached[link]) {
      throw InputError(
          file, linkWhere(link, out.link_line[link]),
          fmt::format("not connected to the root link '{}': the joints form a cycle", roots[0]));
    }
  }
  TiXmlPrinter printer;
  doc.Accept(&printer);
  out.rewritten = printer.CStr();
  return out;
}

// urdfdom logs its errors through console_bridge; collect them instead of printing them.
class ErrorCollector : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!errors.empty()) errors += "; ";
    errors += text;
  }
  std::string errors;
};

urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string& xml, const std::string& file) {
  static std::mutex mutex;  // console_bridge's handler is process-wide
  std::lock_guard lock(mutex);
  ErrorCollector collector;
  console_bridge::useOutputHandler(&collector);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  // urdfdom drops a malformed <collision> with an error message yet returns a model: any error
  // is a failure, so no shape silently disappears.
  if (!model || !collector.errors.empty()) {
    std::string why = collector.errors.empty() ? exception : collector.errors;
    if (why.empty()) why = "rejected without a message";
    throw InputError(file, "", "urdfdom: " + why);
  }
  return model;
}

Pose toPose(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  return makePose(Vec3(pose.position.x, pose.position.y, pose.position.z), Quat(w, x, y, z));
}

std::string resolveMeshPath(const std::string& filename, const std::string& mesh_dir,
                            const std::string& file, const std::string& where) {
  if (filename.rfind("package://", 0) == 0) {
    throw InputError(file, where,
                     fmt::format("mesh '{}': package:// paths are not supported; give a path "
                                 "relative to the URDF file",
                                 filename));
  }
  std::string path = filename.rfind("file://", 0) == 0 ? filename.substr(7) : filename;
  std::filesystem::path p(path);
  if (p.is_relative() && !mesh_dir.empty()) p = std::filesystem::path(mesh_dir) / p;
  return p.string();
}

Shape toShape(const urdf::Geometry& geometry, const CapsuleXml* capsule,
              const std::string& mesh_dir, const std::string& file, const std::string& where) {
  if (capsule != nullptr) {
    requireLength(capsule->radius, file, where, "radius");
    requireLength(capsule->length, file, where, "length");
    return Capsule{capsule->radius, capsule->length};
  }
  switch (geometry.type) {
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(geometry);
      if (!(s.radius > 0)) throw InputError(file, where, "a sphere needs radius > 0");
      requireLength(s.radius, file, where, "radius");
      return Sphere{s.radius};
    }
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(geometry);
      const Vec3 size(b.dim.x, b.dim.y, b.dim.z);
      if (!((size.array() > 0).all())) throw InputError(file, where, "a box needs sizes > 0");
      for (int i = 0; i < 3; ++i) requireLength(size[i], file, where, "size");
      return Box{size};
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      if (!(c.radius > 0 && c.length > 0)) {
        throw InputError(file, where, "a cylinder needs radius > 0 and length > 0");
      }
      requireLength(c.radius, file, where, "radius");
      requireLength(c.length, file, where, "length");
      return Cylinder{c.radius, c.length};
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      const std::string path = resolveMeshPath(m.filename, mesh_dir, file, where);
      std::vector<Vec3> vertices = readMeshVertices(path);
      const Vec3 scale(m.scale.x, m.scale.y, m.scale.z);
      for (Vec3& v : vertices) {
        v = v.cwiseProduct(scale);
        for (int i = 0; i < 3; ++i) requireLength(v[i], file, where, "a mesh vertex (scaled)");
      }
      try {
        return Convex{std::make_shared<const ConvexPolytope>(convexHull(vertices))};
      } catch (const std::invalid_argument& e) {
        throw InputError(file, where,
                         fmt::format("mesh '{}' has no solid convex hull: {}", path, e.what()));
      }
    }
  }
  throw InputError(file, where, "unknown geometry type");
}

RobotModel buildModel(const UrdfXml& xml, const urdf::ModelInterface& urdf_model,
                      const std::string& file, const std::string& mesh_dir) {
  RobotModel model;
  model.name = urdf_model.getName();
  model.source = file;

  // Depth-first from the root, children in the document order of their joints.
  std::map<std::string, std::vector<int>> child_joints;  // parent link -> indices into xml.joints
  std::map<std::string, bool> has_parent;
  for (int j = 0; j < static_cast<int>(xml.joints.size()); ++j) {
    child_joints[xml.joints[j].parent].push_back(j);
    has_parent[xml.joints[j].child] = true;
  }
  std::string root;
  for (const std::string& link : xml.link_names) {
    if (!has_parent.count(link)) root = link;
  }
  std::map<std::string, int> link_index;
  std::vector<std::pair<std::string, int>> stack = {{root, -1}};  // (link, joint into it)
  while (!stack.empty()) {
    const auto [name, xml_joint] = stack.back();
    stack.pop_back();
    const int index = model.numLinks();
    link_index[name] = index;
    Link link;
    link.name = name;
    if (xml_joint >= 0) {
      const JointXml& jx = xml.joints[xml_joint];
      const urdf::JointConstSharedPtr uj = urdf_model.getJoint(jx.name);
      const std::string where = jointWhere(jx.name, jx.line);
      if (!uj) throw InputError(file, where, "urdfdom lost this joint");
      Joint joint;
      joint.name = jx.name;
      joint.parent_link = link_index.at(jx.parent);
      joint.child_link = index;
      joint.X_PJ = toPose(uj->parent_to_joint_origin_transform);
      requirePose(joint.X_PJ, file, where);
      joint.axis_J = Vec3(uj->axis.x, uj->axis.y, uj->axis.z);
      if (uj->type == urdf::Joint::FIXED) {
        joint.type = JointType::kFixed;
      } else {
        if (joint.axis_J.norm() < 1e-12) throw InputError(file, where, "zero joint axis");
        joint.axis_J.normalize();
        joint.type = uj->type == urdf::Joint::REVOLUTE     ? JointType::kRevolute
                     : uj->type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                           : JointType::kPrismatic;
        joint.q_index = model.nq++;
        if (joint.type == JointType::kContinuous) {
          joint.lower = -std::numeric_limits<double>::infinity();
          joint.upper = std::numeric_limits<double>::infinity();
        } else {
          joint.lower = uj->limits->lower;
          joint.upper = uj->limits->upper;
        }
        if (uj->limits) {
          joint.velocity = uj->limits->velocity;
          joint.effort = uj->limits->effort;
        }
      }
      link.parent = joint.parent_link;
      link.joint = static_cast<int>(model.joints.size());
      link.support = model.links[link.parent].support;
      if (joint.type != JointType::kFixed) link.support.push_back(link.joint);
      model.q_joint.resize(model.nq);
      if (joint.q_index >= 0) model.q_joint[joint.q_index] = link.joint;
      model.joints.push_back(joint);
    }
    model.links.push_back(link);
    // Push children in reverse so the first joint in the document is visited first.
    const auto& children = child_joints[name];
    for (auto it = children.rbegin(); it != children.rend(); ++it) {
      stack.push_back({xml.joints[*it].child, *it});
    }
  }
  assert(link_index.size() == xml.link_names.size() && "readUrdfXml checks connectivity");

  for (const auto& [first, second] : xml.disabled_pairs) {
    const int a = link_index.at(first), b = link_index.at(second);
    if (a != b) model.disabled_link_pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(model.disabled_link_pairs.begin(), model.disabled_link_pairs.end());
  model.disabled_link_pairs.erase(
      std::unique(model.disabled_link_pairs.begin(), model.disabled_link_pairs.end()),
      model.disabled_link_pairs.end());
  for (const std::string& link : xml.ground_links)
    model.ground_links.push_back(link_index.at(link));
  std::sort(model.ground_links.begin(), model.ground_links.end());
  model.ground_links.erase(std::unique(model.ground_links.begin(), model.ground_links.end()),
                           model.ground_links.end());

  model.q_lower.resize(model.nq);
  model.q_upper.resize(model.nq);
  model.velocity_limit.resize(model.nq);
  for (int i = 0; i < model.nq; ++i) {
    const Joint& joint = model.joints[model.q_joint[i]];
    model.q_lower[i] = joint.lower;
    model.q_upper[i] = joint.upper;
    model.velocity_limit[i] = joint.velocity;
  }

  for (int l = 0; l < model.numLinks(); ++l) {
    const std::string& name = model.links[l].name;
    const urdf::LinkConstSharedPtr ul = urdf_model.getLink(name);
    for (int c = 0; c < static_cast<int>(ul->collision_array.size()); ++c) {
      const urdf::Collision& collision = *ul->collision_array[c];
      const std::string label = collision.name.empty() ? std::to_string(c) : collision.name;
      const std::string where =
          fmt::format("link '{}' (line {}) <collision> '{}'", name, xml.link_line.at(name), label);
      if (!collision.geometry) throw InputError(file, where, "missing <geometry>");
      const auto capsule = xml.capsules.find({name, c});
      CollisionBody body;
      body.name = name + "/" + label;
      body.link = l;
      body.shape =
          toShape(*collision.geometry, capsule == xml.capsules.end() ? nullptr : &capsule->second,
                  mesh_dir, file, where);
      body.X_LS = toPose(collision.origin);
      requirePose(body.X_LS, file, where);
      model.bodies.push_back(std::move(body));
    }
  }
  return model;
}

}  // namespace

RobotModel loadUrdfString(const std::string& xml, const std::string& source,
                          const std::string& mesh_dir) {
  const UrdfXml parsed = readUrdfXml(xml, source);
  const urdf::ModelInterfaceSharedPtr urdf_model = parseWithUrdfdom(parsed.rewritten, source);
  return buildModel(parsed, *urdf_model, source, mesh_dir);
}

RobotModel loadUrdf(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return loadUrdfString(readTextFile(path, limits::kUrdfBytes), path, dir);
}

}  // namespace baustelle
