// The URDF loader: the shipped robots, the geometry kinds (capsule extension, OBJ and STL meshes)
// and one malformed document per error the loader promises to name.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "robot/test/robot_path.hpp"
#include "robot/urdf.hpp"

namespace baustelle {
namespace {

using test::robotPath;

TEST(Urdf, ShippedCrane) {
  const RobotModel crane = loadUrdf(robotPath("crane"));
  EXPECT_EQ(crane.name, "crane");
  ASSERT_EQ(crane.nq, 6);
  const std::vector<std::string> names = {"crane_slew",     "crane_trolley",    "crane_hoist",
                                          "crane_hook_yaw", "crane_hook_pitch", "crane_hook_roll"};
  const std::vector<JointType> types = {JointType::kContinuous, JointType::kPrismatic,
                                        JointType::kPrismatic,  JointType::kContinuous,
                                        JointType::kRevolute,   JointType::kRevolute};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(crane.qName(i), names[i]);
    EXPECT_EQ(crane.joints[crane.q_joint[i]].type, types[i]) << names[i];
  }
  EXPECT_TRUE(std::isinf(crane.q_lower[0]) && crane.q_lower[0] < 0);
  EXPECT_TRUE(std::isinf(crane.q_upper[3]) && crane.q_upper[3] > 0);
  EXPECT_DOUBLE_EQ(crane.q_lower[4], -0.2);
  EXPECT_DOUBLE_EQ(crane.q_upper[5], 0.2);
  EXPECT_GE(crane.frameIndex("crane_hook"), 0);
  std::vector<std::string> bodies;
  for (const auto& b : crane.bodies) bodies.push_back(b.name);
  EXPECT_EQ(bodies,
            (std::vector<std::string>{"crane_base/mast", "crane_jib/jib", "crane_trolley/trolley",
                                      "crane_hook_block/hook_block", "crane_cable/cable",
                                      "crane_hook_body/hook"}));
  EXPECT_STREQ(shapeKind(crane.bodies[4].shape), "capsule");
  // Self-collision pairs: all but the adjacent links (hook block and hook are joined through the
  // shapeless swivel and gimbal) and the two disabled cable pairs.
  EXPECT_EQ(selfCollisionPairs(crane),
            (std::vector<std::pair<int, int>>{
                {0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 3}, {1, 5}, {2, 5}, {4, 5}}));
  EXPECT_TRUE(linksAdjacent(crane, crane.frameIndex("crane_hook_block"),
                            crane.frameIndex("crane_hook_body")));
  EXPECT_FALSE(
      linksAdjacent(crane, crane.frameIndex("crane_cable"), crane.frameIndex("crane_hook_body")));
  EXPECT_EQ(crane.ground_links, std::vector<int>{crane.frameIndex("crane_base")});
}

TEST(Urdf, ShippedMobile) {
  const RobotModel mobile = loadUrdf(robotPath("mobile"));
  ASSERT_EQ(mobile.nq, 6);
  const std::vector<std::string> names = {"mobile_x",    "mobile_y",         "mobile_yaw",
                                          "mobile_lift", "mobile_arm_pitch", "mobile_wrist_roll"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(mobile.qName(i), names[i]);
  EXPECT_EQ(mobile.joints[mobile.q_joint[2]].type, JointType::kContinuous);
  EXPECT_DOUBLE_EQ(mobile.q_lower[4], 0.0);  // the arm never bends below its joint
  EXPECT_DOUBLE_EQ(mobile.q_lower[0], -60.0);
  EXPECT_DOUBLE_EQ(mobile.q_upper[1], 60.0);
  EXPECT_GE(mobile.frameIndex("mobile_gripper"), 0);
  ASSERT_EQ(mobile.bodies.size(), 4u);
  EXPECT_EQ(mobile.bodies[1].name, "mobile_mast/mast");
  EXPECT_STREQ(shapeKind(mobile.bodies[1].shape), "capsule");
  EXPECT_EQ(mobile.source, robotPath("mobile"));
  EXPECT_EQ(selfCollisionPairs(mobile), (std::vector<std::pair<int, int>>{{0, 2}, {0, 3}, {1, 3}}));
  EXPECT_TRUE(groundContactAllowed(mobile, mobile.frameIndex("mobile_base")));
  EXPECT_TRUE(groundContactAllowed(mobile, mobile.frameIndex("mobile_mast")));
  EXPECT_FALSE(groundContactAllowed(mobile, mobile.frameIndex("mobile_arm")));
}

const char* kHeader = "<?xml version=\"1.0\"?>\n";

std::string oneJointRobot(const std::string& joint_body, const std::string& type = "revolute") {
  return fmt::format(
      "{}<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n"
      "<joint name=\"j\" type=\"{}\">\n{}\n</joint>\n</robot>\n",
      kHeader, type, joint_body);
}
const std::string kParentChild = "<parent link=\"a\"/><child link=\"b\"/>";
const std::string kLimit = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

TEST(Urdf, WellFormedOneJointRobotLoads) {
  const RobotModel m = loadUrdfString(oneJointRobot(kParentChild + kLimit), "one");
  EXPECT_EQ(m.nq, 1);
  EXPECT_EQ(m.links[0].name, "a");
  EXPECT_EQ(m.joints[0].axis_J, Vec3::UnitX());  // URDF's default axis
}

// Each malformed document throws InputError whose message names the source, the element and the
// problem.
struct Malformed {
  const char* label;
  std::string xml;
  std::string where;    // expected in InputError::where()
  std::string problem;  // expected in what()
};

std::string repeat(const std::string& text, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += text;
  return out;
}

TEST(Urdf, MalformedDocumentsNameTheirProblem) {
  const std::vector<Malformed> cases = {
      {"not xml", "<robot name=\"r\">\n<link name=\"a\">\n</robot>", "line 3",
       "not well-formed XML: Error reading end tag"},
      {"unclosed", "<robot name=\"r\"><link name=\"a\">", "end of input", "not well-formed XML"},
      {"empty", "", "", "not well-formed XML: Error document empty"},
      {"not a robot", std::string(kHeader) + "<model name=\"r\"/>", "line 2",
       "root element must be <robot>, found <model>"},
      {"robot without name", "<robot><link name=\"a\"/></robot>", "<robot>",
       "missing attribute 'name'"},
      {"no links", "<robot name=\"r\"/>", "<robot>", "no <link>"},
      {"duplicate link", "<robot name=\"r\"><link name=\"a\"/><link name=\"a\"/></robot>",
       "link 'a'", "duplicate link name"},
      {"missing parent", oneJointRobot("<child link=\"b\"/>" + kLimit), "joint 'j' (line 5)",
       "missing <parent link"},
      {"missing child", oneJointRobot("<parent link=\"a\"/>" + kLimit), "joint 'j'",
       "missing <child link"},
      {"undefined parent", oneJointRobot("<parent link=\"x\"/><child link=\"b\"/>" + kLimit),
       "joint 'j'", "parent link 'x' is not defined"},
      {"own parent", oneJointRobot("<parent link=\"a\"/><child link=\"a\"/>" + kLimit), "joint 'j'",
       "its own parent"},
      {"unknown type", oneJointRobot(kParentChild + kLimit, "spherical"), "joint 'j'",
       "unknown joint type 'spherical'"},
      {"floating", oneJointRobot(kParentChild, "floating"), "joint 'j'",
       "joint type 'floating' is not supported"},
      {"planar", oneJointRobot(kParentChild, "planar"), "joint 'j'",
       "joint type 'planar' is not supported"},
      {"mimic", oneJointRobot(kParentChild + kLimit + "<mimic joint=\"k\"/>"), "joint 'j'",
       "<mimic> joints are not supported"},
      {"missing limit", oneJointRobot(kParentChild, "prismatic"), "joint 'j'",
       "a prismatic joint needs <limit"},
      {"lower above upper",
       oneJointRobot(kParentChild +
                     "<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>"),
       "joint 'j'", "lower = 1 is above upper = -1"},
      {"limit not a number",
       oneJointRobot(kParentChild +
                     "<limit lower=\"abc\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"),
       "joint 'j' (line 5) <limit>", "attribute 'lower' = \"abc\" is not a finite number"},
      {"limit infinite",
       oneJointRobot(kParentChild +
                     "<limit lower=\"-inf\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"),
       "joint 'j' (line 5) <limit>", "'lower' = \"-inf\" is not a finite number"},
      {"missing lower",
       oneJointRobot(kParentChild + "<limit upper=\"1\" effort=\"1\" velocity=\"1\"/>"),
       "joint 'j' (line 5) <limit>", "missing attribute 'lower'"},
      {"missing velocity",
       oneJointRobot(kParentChild + "<limit lower=\"0\" upper=\"1\" effort=\"1\"/>"),
       "joint 'j' (line 5) <limit>", "missing attribute 'velocity'"},
      {"negative effort",
       oneJointRobot(kParentChild +
                     "<limit lower=\"0\" upper=\"1\" effort=\"-1\" velocity=\"1\"/>"),
       "joint 'j'", "effort = -1 is negative"},
      {"zero axis", oneJointRobot(kParentChild + kLimit + "<axis xyz=\"0 0 0\"/>"), "joint 'j'",
       "<axis xyz> must be three numbers"},
      {"two parents",
       "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>"
       "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>"
       "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint></robot>",
       "joint 'j2'", "link 'c' already has the parent joint 'j1'"},
      {"two roots", "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>", "link 'b'",
       "a second root link besides 'a'"},
      {"cycle without root",
       "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
       "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
       "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>",
       "<robot>", "no root link"},
      {"cycle beside the root",
       "<robot name=\"r\"><link name=\"r0\"/><link name=\"a\"/><link name=\"b\"/>"
       "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
       "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>",
       "link 'a'", "not connected to the root link 'r0'"},
      {"bad capsule",
       "<robot name=\"r\"><link name=\"a\"><collision><geometry><capsule radius=\"0\" "
       "length=\"1\"/></geometry></collision></link></robot>",
       "link 'a' <collision> <capsule>", "radius > 0"},
      {"negative box",
       "<robot name=\"r\"><link name=\"a\"><collision name=\"c\"><geometry><box size=\"1 -1 1\"/>"
       "</geometry></collision></link></robot>",
       "link 'a' (line 1) <collision> 'c'", "a box needs sizes > 0"},
      {"package mesh",
       "<robot name=\"r\"><link name=\"a\"><collision><geometry><mesh "
       "filename=\"package://x/m.stl\"/></geometry></collision></link></robot>",
       "link 'a'", "package:// paths are not supported"},
      {"exclusion of an unknown link",
       "<robot name=\"r\"><link name=\"a\"/><disable_collisions link1=\"a\" link2=\"z\"/>"
       "</robot>",
       "<disable_collisions> (line 1)", "link 'z' is not defined"},
      {"ground exclusion without link",
       "<robot name=\"r\"><link name=\"a\"/><disable_ground_collision/></robot>",
       "<disable_ground_collision>", "missing attribute 'link'"},
      // Issue 18: values the kinematics cannot use (a mobile joint origin of 1e200 crashed
      // komo::mobileConfigurationFor; a velocity of 0 gave a plan its verifier rejects).
      {"zero velocity",
       oneJointRobot(kParentChild + "<limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"0\"/>"),
       "joint 'j'", "velocity = 0 must be > 0"},
      {"huge origin", oneJointRobot(kParentChild + kLimit + "<origin xyz=\"1e200 0 0\"/>"),
       "joint 'j'", "<origin xyz> = 1e+200 is not a finite length within +-10000 m"},
      {"huge limit",
       oneJointRobot(
           kParentChild + "<limit lower=\"0\" upper=\"1e300\" effort=\"1\" velocity=\"1\"/>",
           "prismatic"),
       "joint 'j'", "is beyond +-10000"},
      {"huge box",
       "<robot name=\"r\"><link name=\"a\"><collision name=\"c\"><geometry><box "
       "size=\"1 1e30 1\"/></geometry></collision></link></robot>",
       "link 'a' (line 1) <collision> 'c'", "size = 1e+30 is not a finite length"},
      {"huge collision origin",
       "<robot name=\"r\"><link name=\"a\"><collision name=\"c\"><origin xyz=\"0 0 -1e9\"/>"
       "<geometry><box size=\"1 1 1\"/></geometry></collision></link></robot>",
       "link 'a' (line 1) <collision> 'c'", "<origin xyz> = -1000000000 is not"},
      {"not UTF-8", "<robot name=\"r\"><link name=\"a\xff\"/></robot>", "line 1, column 30",
       "not UTF-8 text"},
      {"nested 50000 deep", "<robot name=\"r\">" + repeat("<a>", 50000), "line 1, column 398",
       "elements nested deeper than 128 levels"},
      // urdfdom's own checks come through with its message.
      {"bad origin", oneJointRobot(kParentChild + kLimit + "<origin xyz=\"1 2\"/>"), "",
       "urdfdom: Parser found 2 elements but 3 expected"},
      // urdfdom drops such a collision, logs an error and returns a model: still an error here.
      {"dropped collision",
       "<robot name=\"r\"><link name=\"a\"><collision><geometry><box size=\"1 1\"/></geometry>"
       "</collision></link></robot>",
       "", "urdfdom: Parser found 2 elements but 3 expected while parsing vector [1 1]"},
      {"unknown geometry",
       "<robot name=\"r\"><link name=\"a\"><collision><geometry><cone radius=\"1\"/>"
       "</geometry></collision></link></robot>",
       "", "Unknown geometry type 'cone'"},
  };
  for (const Malformed& c : cases) {
    try {
      loadUrdfString(c.xml, "test.urdf");
      ADD_FAILURE() << c.label << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "test.urdf") << c.label;
      EXPECT_NE(e.where().find(c.where), std::string::npos)
          << c.label << ": where = '" << e.where() << "', expected '" << c.where << "'";
      EXPECT_NE(std::string(e.what()).find(c.problem), std::string::npos)
          << c.label << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << c.label << ": one line";
    }
  }
}

TEST(Urdf, MissingFileNamesIt) {
  try {
    loadUrdf("/nonexistent/robot.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/robot.urdf");
    EXPECT_NE(std::string(e.what()).find("cannot read: No such file"), std::string::npos);
  }
}

class UrdfMeshes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           fmt::format("baustelle_urdf_test_{}", ::testing::UnitTest::GetInstance()->random_seed());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// The unit cube's 8 corners, scaled by 2 and shifted, as OBJ; the URDF scales by 0.5 back.
TEST_F(UrdfMeshes, ObjAsConvexHullOfScaledVertices) {
  std::ofstream(dir_ / "cube.obj") << "# cube\nv 0 0 0\nv 2 0 0\nv 0 2 0\nv 2 2 0\n"
                                      "v 0 0 2\nv 2 0 2\nv 0 2 2\nv 2 2 2\nv 1 1 1\nf 1 2 3\n";
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"><collision name=\"m\"><origin xyz=\"0 0 1\"/>"
      "<geometry><mesh filename=\"cube.obj\" scale=\"0.5 0.5 0.5\"/></geometry></collision>"
      "</link></robot>";
  const RobotModel m = loadUrdfString(xml, "mesh.urdf", dir_.string());
  ASSERT_EQ(m.bodies.size(), 1u);
  const auto& convex = std::get<Convex>(m.bodies[0].shape);
  EXPECT_EQ(convex.polytope->vertices.size(), 8u);  // the interior vertex is not on the hull
  EXPECT_NEAR(volume(*convex.polytope), 1.0, 1e-12);
  EXPECT_NEAR(m.bodies[0].X_LS.translation().z(), 1.0, 1e-15);
}

void writeBinaryStl(const std::filesystem::path& path, const std::vector<Vec3>& tri_vertices) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "solid but binary";  // binary files may start with "solid"
  out.write(header, 80);
  const std::uint32_t count = static_cast<std::uint32_t>(tri_vertices.size() / 3);
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (std::uint32_t t = 0; t < count; ++t) {
    float data[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c)
        data[3 + 3 * k + c] = static_cast<float>(tri_vertices[3 * t + k][c]);
    }
    out.write(reinterpret_cast<const char*>(data), sizeof data);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

TEST_F(UrdfMeshes, BinaryAndAsciiStlTetrahedron) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
  writeBinaryStl(dir_ / "tet.stl", {a, c, b, a, b, d, a, d, c, b, c, d});
  std::ofstream(dir_ / "tet_ascii.STL")
      << "solid tet\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n"
         "   vertex 1 0 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n"
         "   vertex 1 0 0\n   vertex 0 1 0\n   vertex 0 0 1\n  endloop\n endfacet\nendsolid tet\n";
  for (const char* file : {"tet.stl", "tet_ascii.STL"}) {
    const std::string xml = fmt::format(
        "<robot name=\"r\"><link name=\"a\"><collision><geometry><mesh filename=\"{}\"/>"
        "</geometry></collision></link></robot>",
        (dir_ / file).string());  // absolute path
    const RobotModel m = loadUrdfString(xml, "mesh.urdf");
    const auto& convex = std::get<Convex>(m.bodies[0].shape);
    EXPECT_EQ(convex.polytope->vertices.size(), 4u) << file;
    EXPECT_NEAR(volume(*convex.polytope), 1.0 / 6.0, 1e-7) << file;
  }
}

TEST_F(UrdfMeshes, FlatMeshIsAnInputError) {
  std::ofstream(dir_ / "flat.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"><collision><geometry><mesh filename=\"flat.obj\"/>"
      "</geometry></collision></link></robot>";
  EXPECT_THROW(loadUrdfString(xml, "mesh.urdf", dir_.string()), InputError);
  const std::string missing =
      "<robot name=\"r\"><link name=\"a\"><collision><geometry><mesh filename=\"none.obj\"/>"
      "</geometry></collision></link></robot>";
  EXPECT_THROW(loadUrdfString(missing, "mesh.urdf", dir_.string()), InputError);
}

TEST(Urdf, CapsuleExtensionAndPrimitiveShapes) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\">"
      "<visual><geometry><capsule radius=\"0.5\" length=\"2\"/></geometry></visual>"
      "<collision name=\"s\"><geometry><sphere radius=\"0.25\"/></geometry></collision>"
      "<collision name=\"c\"><origin rpy=\"0 1.5707963267948966 0\"/>"
      "<geometry><capsule radius=\"0.1\" length=\"3\"/></geometry></collision>"
      "<collision><geometry><cylinder radius=\"0.2\" length=\"1\"/></geometry></collision>"
      "<collision name=\"b\"><geometry><box size=\"1 2 3\"/></geometry></collision>"
      "</link></robot>";
  const RobotModel m = loadUrdfString(xml);
  ASSERT_EQ(m.bodies.size(), 4u);
  EXPECT_DOUBLE_EQ(std::get<Sphere>(m.bodies[0].shape).radius, 0.25);
  const auto& capsule = std::get<Capsule>(m.bodies[1].shape);
  EXPECT_DOUBLE_EQ(capsule.radius, 0.1);
  EXPECT_DOUBLE_EQ(capsule.length, 3.0);
  EXPECT_LT((m.bodies[1].X_LS.linear().col(2) - Vec3::UnitX()).norm(), 1e-12);  // rpy applied
  EXPECT_EQ(m.bodies[2].name, "a/2");
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(m.bodies[2].shape).length, 1.0);
  EXPECT_EQ(std::get<Box>(m.bodies[3].shape).size, Vec3(1, 2, 3));
}

TEST(Urdf, WithJointLimitsNarrowsOnly) {
  const RobotModel mobile = loadUrdf(robotPath("mobile"));
  Eigen::VectorXd lo = mobile.q_lower, hi = mobile.q_upper;
  lo[0] = -20;
  hi[0] = 20;
  const RobotModel narrowed = withJointLimits(mobile, lo, hi);
  EXPECT_EQ(narrowed.q_lower[0], -20);
  EXPECT_EQ(narrowed.joints[narrowed.q_joint[0]].upper, 20);
  EXPECT_EQ(mobile.q_lower[0], -60);  // the original is untouched
  hi[0] = 70;
  EXPECT_THROW(withJointLimits(mobile, lo, hi), std::invalid_argument);
  hi[0] = -30;
  EXPECT_THROW(withJointLimits(mobile, lo, hi), std::invalid_argument);
}

}  // namespace
}  // namespace baustelle
