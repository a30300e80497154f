#include "axisbench/sim/urdf.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"

namespace axisbench::sim {
namespace {

namespace fs = std::filesystem;

// A minimal valid two-link robot; each bad-input case edits one element of it.
std::string TwoLinkUrdf(const std::string& joint_type = "revolute",
                        const std::string& limit = R"(lower="-1" upper="1")",
                        const std::string& geometry = R"(<box size="0.1 0.1 0.1"/>)") {
  return R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type=")" + joint_type + R"(">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit )" + limit + R"( effort="10" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry>)" + geometry + R"(</geometry></visual>
  </link>
</robot>)";
}

fs::path WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

std::string LoadError(const fs::path& path) {
  try {
    LoadUrdf(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void ExpectContains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' lacks '" << part << "'";
}

TEST(UrdfTest, LoadsTheUr5eWithGripper) {
  const RobotModel m = LoadUrdf(core::ResolveResource("robots/ur5e_rg2.urdf"));
  EXPECT_EQ(m.name, "ur5e_rg2");
  int movable = 0;
  for (const auto& j : m.joints) movable += j.movable();
  EXPECT_EQ(movable, 8);  // six arm joints, two fingers
  const Joint& right = m.joints[m.JointIndex("right_finger_joint")];
  ASSERT_TRUE(right.mimic.has_value());
  EXPECT_EQ(m.joints[right.mimic->joint].name, "left_finger_joint");
  const Joint& elbow = m.joints[m.JointIndex("elbow_joint")];
  EXPECT_DOUBLE_EQ(elbow.effort, 150.0);
  EXPECT_NEAR(elbow.upper, M_PI, 1e-12);
  EXPECT_NO_THROW(m.LinkIndex("wrist_camera"));
  EXPECT_NO_THROW(m.LinkIndex("tcp"));
  // Parents precede children.
  for (const auto& j : m.joints) EXPECT_LT(j.parent_link, j.child_link);
}

TEST(UrdfTest, MissingFileNamesTheFile) {
  const std::string msg = LoadError("/nonexistent/robot.urdf");
  ExpectContains(msg, "/nonexistent/robot.urdf");
}

TEST(UrdfTest, MalformedXmlNamesTheFile) {
  const auto p = WriteTemp("axb_malformed.urdf", "<robot name=\"x\"><link name=\"a\">");
  const std::string msg = LoadError(p);
  ExpectContains(msg, p.string());
  ExpectContains(msg, "invalid URDF");
}

TEST(UrdfTest, UnknownJointTypeNamesTheJoint) {
  const auto p = WriteTemp("axb_joint_type.urdf", TwoLinkUrdf("spiral"));
  const std::string msg = LoadError(p);
  ExpectContains(msg, p.string());
  ExpectContains(msg, "j1");
  ExpectContains(msg, "spiral");
}

TEST(UrdfTest, MissingMeshNamesLinkAndFile) {
  const auto p = WriteTemp("axb_mesh.urdf",
                           TwoLinkUrdf("revolute", R"(lower="-1" upper="1")",
                                       R"(<mesh filename="meshes/nothere.stl"/>)"));
  const std::string msg = LoadError(p);
  ExpectContains(msg, p.string());
  ExpectContains(msg, "<link name=\"arm\"> <visual>");
  ExpectContains(msg, "meshes/nothere.stl");
}

TEST(UrdfTest, InvertedLimitNamesTheJoint) {
  const auto p = WriteTemp("axb_limit.urdf", TwoLinkUrdf("revolute", R"(lower="1" upper="-1")"));
  const std::string msg = LoadError(p);
  ExpectContains(msg, p.string());
  ExpectContains(msg, "<joint name=\"j1\">");
  ExpectContains(msg, "lower 1 > upper -1");
}

TEST(UrdfTest, ValidTwoLinkParses) {
  const RobotModel m = ParseUrdf(TwoLinkUrdf(), "inline", fs::temp_directory_path());
  ASSERT_EQ(m.links.size(), 2u);
  EXPECT_EQ(m.joints[0].type, JointType::kRevolute);
  EXPECT_DOUBLE_EQ(m.joints[0].lower, -1.0);
}

}  // namespace
}  // namespace axisbench::sim
