#include "axisbench/demo/demo.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/error.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/io/demo_file.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/score/report.hpp"
#include "axisbench/sim/urdf.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"
#include "common/subprocess.hpp"

namespace axisbench::demo {

using rollout::IntrinsicsOf;
using score::RateJson;

namespace {

namespace fs = std::filesystem;
constexpr double kReplayTolerance = 0.0;  // bit for bit (same build, same machine)

class DemoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("axb_demo_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Generate(const std::string& task, int workers, int episodes) {
    DemoOptions o;
    o.task = core::ResolveResource(task);
    o.episodes = episodes;
    o.seed = 5;
    o.workers = workers;
    o.progress = false;
    o.out = dir_ / (fs::path(task).stem().string() + "_w" + std::to_string(workers) + ".hdf5");
    const DemoSummary s = GenerateDemos(o);
    EXPECT_EQ(s.attempted, episodes);
    EXPECT_EQ(s.kept, episodes);  // the expert succeeds on these seeds
    EXPECT_FALSE(fs::exists(o.out.string() + ".partial"));
    return o.out;
  }
  fs::path dir_;
};

TEST_F(DemoTest, WorkerCountDoesNotChangeTheFileAndEveryDemoReplays) {
  const fs::path one = Generate("tasks/pick_up_bowl.json", 1, 3);
  const fs::path two = Generate("tasks/pick_up_bowl.json", 2, 3);
  const io::DemoReader a(one), b(two);
  ASSERT_EQ(a.num_demos(), 3);
  ASSERT_EQ(b.num_demos(), 3);
  for (int k = 0; k < 3; ++k) {
    const io::DemoRecord da = a.Read(k), db = b.Read(k);
    EXPECT_EQ(da.actions, db.actions);
    EXPECT_EQ(da.states, db.states);
    EXPECT_EQ(da.seed, db.seed);
    const ReplayResult r = ReplayDemo(one, k);
    EXPECT_LE(r.max_state_error, kReplayTolerance);
    EXPECT_TRUE(r.stored_success);
    EXPECT_EQ(r.replayed_success, r.stored_success);
    EXPECT_EQ(r.steps, da.num_samples());
  }
  const auto env = nlohmann::json::parse(a.env_args());
  EXPECT_EQ(env["task_name"], "pick_up_bowl");
  EXPECT_EQ(env["seed"], 5);
  // The Python checker accepts the file.
  const auto check = testing::RunProcess(
      {"/usr/bin/python3", (core::ResourceRoot() / "scripts/inspect_demos.py").string(),
       one.string(), "--json"});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

// Every task with more than one body or an articulated object: one demo each is recorded by
// the worker process and replays to the same states, bit for bit, in this one. These caught
// two faults: the expert executing actions its demos did not store (a GCC 12 -O3 miscompile of
// the float32 rounding, CMakeLists.txt) and Bullet's dbvt broadphase ordering contacts by heap
// address (World::SetState's rebuild then stepped differently; src/sim/world.cpp).
class TaskDemoTest : public DemoTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(TaskDemoTest, RecordsAndReplays) {
  const fs::path file = Generate("tasks/" + GetParam() + ".json", 1, 1);
  const io::DemoReader reader(file);
  ASSERT_EQ(reader.num_demos(), 1);
  const ReplayResult r = ReplayDemo(file, 0);
  EXPECT_LE(r.max_state_error, kReplayTolerance);
  EXPECT_TRUE(r.stored_success);
  EXPECT_EQ(r.replayed_success, r.stored_success);
  EXPECT_EQ(r.steps, reader.Read(0).num_samples());
}

INSTANTIATE_TEST_SUITE_P(Tasks, TaskDemoTest,
                         ::testing::Values("close_pot", "turn_on_stove", "put_both", "stove_moka",
                                           "flip_pot", "open_drawer", "pick_place_bowl"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// The world model is built once per worker: a worker's episodes parse neither the robot's URDF
// nor an articulated object's again (a task with a stove's URDF).
TEST_F(DemoTest, AWorkerParsesEachUrdfOnceForAllItsEpisodes) {
  constexpr int kEpisodes = 3;
  DemoOptions o;
  o.task = core::ResolveResource("tasks/turn_on_stove.json");
  o.episodes = kEpisodes;
  o.seed = 5;
  o.progress = false;
  const task::TaskSpec task = task::LoadTask(o.task);
  ASSERT_EQ(task.articulated.size(), 1u);
  const fs::path robot = core::ResolveResource(sim::WorldSpec().robot_urdf);
  const fs::path stove = core::ResolveResource(task.articulated[0].spec.urdf);
  const int robot_before = sim::UrdfParseCount(robot), stove_before = sim::UrdfParseCount(stove);
  const fs::path log = dir_ / "part0.log";
  RecordDemoPart(o, task, 0, 1, dir_ / "part0.hdf5", log);
  EXPECT_EQ(sim::UrdfParseCount(robot), robot_before + 1);
  EXPECT_EQ(sim::UrdfParseCount(stove), stove_before + 1);
  std::ifstream in(log);
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  EXPECT_EQ(lines, kEpisodes);
}

TEST_F(DemoTest, AKnownColourObjectLandsWhereTheCameraModelPutsIt) {
  // The pear is a green sphere: at step 0 the pixel where the stored front camera projects its
  // centre is green, in the stored image read back with row 0 at the top.
  const fs::path file = Generate("tasks/pick_up_pear.json", 1, 1);
  const io::DemoReader reader(file);
  const io::DemoRecord demo = reader.Read(0, true);
  const task::TaskSpec task = task::LoadTask(core::ResolveResource("tasks/pick_up_pear.json"));
  const auto& images = demo.images.at("agentview_rgb");
  const auto& K = demo.arrays.at("agentview_intrinsics").values;    // row-major, step 0 first
  const auto& T = demo.arrays.at("agentview_extrinsics").values;
  core::Camera camera;
  camera.intrinsics = IntrinsicsOf(task.cameras.front.intrinsics);
  EXPECT_DOUBLE_EQ(K[0], camera.intrinsics.fx);
  Eigen::Matrix4d T_cw;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T_cw(r, c) = T[4 * r + c];
  }
  camera.X_WC.matrix() = T_cw.inverse();
  // The pear's centre: the first object's position in the stored state.
  const int object_at = demo.state_size - 20;  // one object: 20 state entries, last
  const Eigen::Vector3d p(demo.states[object_at], demo.states[object_at + 1],
                          demo.states[object_at + 2]);
  const auto px = camera.Project(p);
  ASSERT_TRUE(px.has_value());
  const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
  ASSERT_TRUE(u >= 0 && u < images.width && v >= 0 && v < images.height);
  const uint8_t* rgb = &images.rgb[(static_cast<size_t>(v) * images.width + u) * 3];
  EXPECT_GT(rgb[1], rgb[0] + 20) << "pixel (" << u << ", " << v << ") is not the pear's green";
  EXPECT_GT(rgb[1], rgb[2] + 20);
}

// pick_up_bowl with small images (the cue arrays of 256² views would make a slow test).
fs::path SmallImageTask(const fs::path& dir, int size) {
  core::Json j = core::ReadJsonFile(core::ResolveResource("tasks/pick_up_bowl.json"));
  for (const char* view : {"front", "wrist"}) {
    j["cameras"][view]["width"] = size;
    j["cameras"][view]["height"] = size;
  }
  const fs::path path = dir / "small_bowl.json";
  core::WriteJsonFile(path, j);
  return path;
}

TEST_F(DemoTest, CuesAndAzimuthsAreRecordedAndTheCuesCommandReproducesThem) {
  constexpr int kSize = 48;             // pixels
  constexpr double kPluckerTol = 1e-6;  // float32 rays, direct vs re-rendered
  // plucker_64 has its own resolution, unlike the RGB's kSize: its arrays are 64 x 64 x 6.
  const std::vector<std::string> all = {"axis_cue", "reticle", "trace", "plucker", "plucker_64"};
  DemoOptions o;
  o.task = SmallImageTask(dir_, kSize);
  o.episodes = 3;
  o.seed = 2;
  o.progress = false;
  o.cues = all;
  o.azimuths_deg = {-45.0, 0.0, 22.5};
  o.out = dir_ / "direct.hdf5";
  GenerateDemos(o);
  DemoOptions plain = o;
  plain.cues = std::vector<std::string>{"axis_cue"};
  plain.out = dir_ / "plain.hdf5";
  GenerateDemos(plain);

  const io::DemoReader direct(o.out);
  const auto listed = nlohmann::json::parse(direct.DataAttribute("cues").value());
  ASSERT_EQ(listed.size(), 5u);
  EXPECT_EQ(listed[3]["type"], "plucker");
  EXPECT_EQ(listed[4]["size_px"], 64);
  ASSERT_EQ(direct.num_demos(), 3);
  for (int k = 0; k < 3; ++k) {
    const io::DemoRecord d = direct.Read(k, true);
    const int T = d.num_samples();
    EXPECT_EQ(d.attributes.at("azimuth_offset_deg"), o.azimuths_deg[k]);
    for (const char* view : {kFrontDatasetView, kWristDatasetView}) {
      for (const char* name : {"axis_cue", "reticle", "trace"}) {
        const auto& img = d.images.at(std::string(view) + "_" + name);
        EXPECT_EQ(img.frames(), T);
        EXPECT_EQ(img.width, kSize);
      }
      const auto& rays = d.float32_arrays.at(std::string(view) + "_plucker");
      EXPECT_EQ(rays.frame_shape, (std::vector<int>{kSize, kSize, 6}));
      EXPECT_EQ(rays.frames(), T);
      const auto& rays_64 = d.float32_arrays.at(std::string(view) + "_plucker_64");
      EXPECT_EQ(rays_64.frame_shape, (std::vector<int>{64, 64, 6}));
      EXPECT_EQ(rays_64.frames(), T);
      EXPECT_EQ(rays_64.values.size(), static_cast<size_t>(T) * 64 * 64 * 6);
    }
  }
  // The viewpoint moves the front camera, so the extrinsics differ between demos 0 and 1.
  const auto e0 = direct.Read(0, true).arrays.at("agentview_extrinsics").values;
  const auto e1 = direct.Read(1, true).arrays.at("agentview_extrinsics").values;
  EXPECT_NE(std::vector<double>(e0.begin(), e0.begin() + 16),
            std::vector<double>(e1.begin(), e1.begin() + 16));

  // Added afterwards to the file recorded without them: the same arrays.
  AddCuesOptions add;
  add.demos = plain.out;
  add.out = dir_ / "added.hdf5";
  add.cues = {"reticle", "trace", "plucker", "plucker_64"};
  const auto before = fs::last_write_time(plain.out);
  const AddCuesSummary summary = AddCuesToDemos(add);
  EXPECT_EQ(summary.demos, 3);
  EXPECT_EQ(fs::last_write_time(plain.out), before);
  EXPECT_FALSE(fs::exists(add.out.string() + ".partial"));
  const io::DemoReader added(add.out);
  EXPECT_EQ(nlohmann::json::parse(added.DataAttribute("cues").value()).size(), 5u);
  for (int k = 0; k < 3; ++k) {
    const io::DemoRecord a = added.Read(k, true), d = direct.Read(k, true);
    EXPECT_EQ(a.states, d.states);
    for (const auto& [key, img] : d.images) {
      ASSERT_EQ(a.images.count(key), 1u) << key;
      EXPECT_TRUE(a.images.at(key).rgb == img.rgb) << "demo " << k << " " << key;
    }
    EXPECT_EQ(a.float32_arrays.size(), 4u);  // plucker and plucker_64 of both views
    for (const auto& [key, rays] : d.float32_arrays) {
      EXPECT_EQ(a.float32_arrays.at(key).frame_shape, rays.frame_shape) << key;
      const auto& b = a.float32_arrays.at(key).values;
      ASSERT_EQ(b.size(), rays.values.size());
      double worst = 0.0;
      for (size_t i = 0; i < b.size(); ++i) {
        worst = std::max(worst, static_cast<double>(std::abs(b[i] - rays.values[i])));
      }
      EXPECT_LE(worst, kPluckerTol) << key;
    }
  }
  // The Python checker accepts both files with the cues listed.
  const auto check = testing::RunProcess(
      {"/usr/bin/python3", (core::ResourceRoot() / "scripts/inspect_demos.py").string(),
       add.out.string(), "--cues", "plucker,reticle,trace,plucker_64"});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  // The input is never the output.
  AddCuesOptions same = add;
  same.out = add.demos;
  EXPECT_THROW(AddCuesToDemos(same), InputError);
}

TEST(DemoSummaryTest, FactsCountEveryEpisodeAndGiveTheExpertsRateWithItsWilsonInterval) {
  DemoSummary s;
  s.attempted = 40;
  s.kept = 37;
  s.failed = 3;
  s.wall_s = 30.0;
  const core::Json j = s.ToJson();
  EXPECT_EQ(j["episodes"].get<int>(), 40);
  EXPECT_EQ(j["kept"].get<int>(), 37);
  EXPECT_EQ(j["failed"].get<int>(), 3);
  EXPECT_EQ(j["expert"], RateJson(37, 40));  // kept or not, every episode run counts
  EXPECT_EQ(j["demos_per_min"].get<double>(), 80.0);
  EXPECT_EQ(j["wall_s"].get<double>(), 30.0);
}

}  // namespace
}  // namespace axisbench::demo
