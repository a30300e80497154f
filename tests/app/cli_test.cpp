// The axisbench command as a user runs it: exit codes and one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/subprocess.hpp"

namespace axisbench {
namespace {

namespace fs = std::filesystem;
using testing::RunProcess;

fs::path WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

std::string Robot(const std::string& joint_type, const std::string& limit,
                  const std::string& geometry) {
  return R"(<robot name="r"><link name="base"/>
  <joint name="j1" type=")" + joint_type + R"("><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit )" + limit + R"( effort="10" velocity="1"/></joint>
  <link name="arm"><inertial><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry>)" + geometry + R"(</geometry></visual></link></robot>)";
}

void ExpectOneLineError(const fs::path& urdf, const std::string& element) {
  const auto r = RunProcess({AXISBENCH_BINARY, "info", "--urdf", urdf.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(urdf.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(element), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliTest, BadRobotFilesExitTwoWithOneLineNamingFileAndElement) {
  const std::string box = R"(<box size="0.1 0.1 0.1"/>)";
  ExpectOneLineError("/nonexistent/robot.urdf", "not found");
  ExpectOneLineError(WriteTemp("axb_cli_xml.urdf", "<robot name='r'><link name='a'>"),
                     "invalid URDF");
  ExpectOneLineError(WriteTemp("axb_cli_type.urdf", Robot("spiral", R"(lower="0" upper="1")", box)),
                     "j1");
  ExpectOneLineError(WriteTemp("axb_cli_mesh.urdf", Robot("revolute", R"(lower="0" upper="1")",
                                                          R"(<mesh filename="gone.stl"/>)")),
                     "<link name=\"arm\">");
  ExpectOneLineError(WriteTemp("axb_cli_limit.urdf", Robot("revolute", R"(lower="1" upper="0")", box)),
                     "<joint name=\"j1\">");
}

TEST(CliTest, UnknownOptionIsUsageErrorExitTwo) {
  const auto r = RunProcess({AXISBENCH_BINARY, "info", "--no-such-flag"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(CliTest, InfoReportsTheHomeTcpPose) {
  const auto r = RunProcess({AXISBENCH_BINARY, "info"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("tcp at home    xyz [0.4500, 0.0000, 0.2500] m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right_finger_joint"), std::string::npos);
}

TEST(CliTest, BenchPhysicsJsonHasTheNamedFigure) {
  const auto r = RunProcess({AXISBENCH_BINARY, "bench", "physics", "--json", "--steps", "5",
                             "--repeats", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"control_steps_per_s\":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"solver_iterations\":50"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"plain_bullet_control_steps_per_s\":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"harness_over_plain_ratio\":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"plain_matches_harness\":true"), std::string::npos) << r.out;
}

TEST(CliTest, BenchRenderJsonHasTheNamedFigureAndSettings) {
  const auto r = RunProcess({AXISBENCH_BINARY, "bench", "render", "--json", "--size", "32",
                             "--observations", "3", "--repeats", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("benchmark"), "render");
  for (const char* key : {"observations_per_s", "renders_per_s", "ms_per_observation"}) {
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  }
  const auto& settings = j.at("settings");
  EXPECT_EQ(settings.at("width"), 32);
  EXPECT_EQ(settings.at("views"), 2);
  EXPECT_EQ(settings.at("cues"), "axis_cue");
  EXPECT_EQ(settings.at("observations"), 3);
  EXPECT_GT(settings.at("shapes").get<int>(), 0);
  EXPECT_GT(settings.at("triangles").get<int>(), 0);
}

TEST(CliTest, BenchPolicyJsonHasServerAndNullPolicyRowsForOneAndTwoWorkers) {
  const auto r = RunProcess({AXISBENCH_BINARY, "bench", "policy", "--json", "--repeats", "2",
                             "--loop-episodes", "2", "--loop-steps", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::vector<std::pair<std::string, int>> rows;
  for (const auto& row : j.at("closed_loop")) {
    rows.emplace_back(row.at("policy").get<std::string>(), row.at("workers").get<int>());
    EXPECT_EQ(row.at("steps").get<int>(), 2 * 3) << row;  // every episode ran all its steps
    EXPECT_GT(row.at("control_steps_per_s").get<double>(), 0.0) << row;
  }
  const std::vector<std::pair<std::string, int>> expected = {{"reference_server", 1},
                                                             {"reference_server", 2},
                                                             {"null_in_process", 1},
                                                             {"null_in_process", 2}};
  EXPECT_EQ(rows, expected);
  for (const char* key : {"speedup_2_workers_reference_server", "speedup_2_workers_null_policy",
                          "query_overhead_ms"}) {
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  }
}

}  // namespace
}  // namespace axisbench
