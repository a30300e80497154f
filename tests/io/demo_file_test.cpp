#include "common/errors.hpp"
#include "axisbench/io/demo_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "common/subprocess.hpp"

namespace axisbench::io {
namespace {

using axisbench::testing::MessageOf;

constexpr int kHeight = 4, kWidth = 6;  // tiny images, pixels
constexpr int kStateSize = 11;
const char* const kPython = "/usr/bin/python3";  // Debian's, with h5py

std::filesystem::path RepoRoot() {
  const char* env = std::getenv("AXISBENCH_ROOT");
  return env != nullptr && *env != '\0'
             ? std::filesystem::path(env)
             : std::filesystem::path(AXISBENCH_TEST_DATA_DIR).parent_path();
}

class DemoFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("axisbench_io_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// A demo of `steps` samples in the documented layout, every value distinct and seeded by `k`,
// with a pure red pixel at row 0, column kWidth - 1 of agentview_rgb's frame 0.
DemoRecord MakeDemo(int k, int steps) {
  DemoRecord d;
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < 7; ++i) d.actions.push_back(0.001f * (100 * k + 10 * t + i));
    for (int i = 0; i < kStateSize; ++i) d.states.push_back(1e-3 * (1000 * k + 20 * t + i) + 1e-12);
    d.rewards.push_back(t == steps - 1 ? 1 : 0);
    d.dones.push_back(t == steps - 1 ? 1 : 0);
  }
  d.state_size = kStateSize;
  for (const char* view : {"agentview", "eye_in_hand"}) {
    for (const char* kind : {"rgb", "axis_cue"}) {
      ImageSequence img{kHeight, kWidth, {}};
      for (int i = 0; i < steps * kHeight * kWidth * 3; ++i) img.rgb.push_back((i + k) % 200);
      d.images[std::string(view) + "_" + kind] = img;
    }
    ArraySequence K{{3, 3}, {}}, T_cw{{4, 4}, {}};
    for (int t = 0; t < steps; ++t) {
      const double f = 100.0 + t;
      for (double v : {f, 0.0, 2.5, 0.0, f, 1.5, 0.0, 0.0, 1.0}) K.values.push_back(v);
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c)
          T_cw.values.push_back(r == c ? 1.0 : (r < 3 && c == 3 ? 0.1 * t : 0.0));
      }
    }
    d.arrays[std::string(view) + "_intrinsics"] = K;
    d.arrays[std::string(view) + "_extrinsics"] = T_cw;
  }
  uint8_t* red = &d.images["agentview_rgb"].rgb[(kWidth - 1) * 3];
  red[0] = 255, red[1] = 0, red[2] = 0;
  for (auto [key, n] :
       {std::pair{"ee_pos", 3}, {"ee_ori", 3}, {"gripper_states", 2}, {"joint_states", 6}}) {
    ArraySequence a{{n}, {}};
    for (int i = 0; i < steps * n; ++i) a.values.push_back(0.5 * k + 0.01 * i);
    d.arrays[key] = a;
  }
  d.seed = 1000 + k;
  d.success = k % 2 == 0;
  return d;
}

const std::string kEnvArgs =
    R"({"env_name": "pick_up_bowl", "harness_version": "0.1.0", "seed": 7})";

void ExpectSameDemo(const DemoRecord& a, const DemoRecord& b) {
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.state_size, b.state_size);
  EXPECT_EQ(a.states, b.states);  // bit for bit
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.dones, b.dones);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.success, b.success);
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [key, img] : a.images) {
    ASSERT_EQ(b.images.count(key), 1u) << key;
    EXPECT_EQ(img.height, b.images.at(key).height);
    EXPECT_EQ(img.width, b.images.at(key).width);
    EXPECT_EQ(img.rgb, b.images.at(key).rgb) << key;
  }
  ASSERT_EQ(a.arrays.size(), b.arrays.size());
  for (const auto& [key, arr] : a.arrays) {
    ASSERT_EQ(b.arrays.count(key), 1u) << key;
    EXPECT_EQ(arr.frame_shape, b.arrays.at(key).frame_shape) << key;
    EXPECT_EQ(arr.values, b.arrays.at(key).values) << key;
  }
}

TEST_F(DemoFileTest, WrittenDemosReadBackExactly) {
  const auto path = dir_ / "demos.hdf5";
  const std::vector<DemoRecord> demos = {MakeDemo(0, 5), MakeDemo(1, 3), MakeDemo(2, 8)};
  DemoWriter w(path, kEnvArgs);
  for (size_t k = 0; k < demos.size(); ++k) EXPECT_EQ(w.AddDemo(demos[k]), static_cast<int>(k));
  EXPECT_EQ(w.total_samples(), 16);
  w.Close();
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(w.partial_path()));

  const DemoReader r(path);
  EXPECT_EQ(r.env_args(), kEnvArgs);
  EXPECT_EQ(r.total(), 16);
  ASSERT_EQ(r.num_demos(), 3);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const auto info = r.Info(k);
    EXPECT_EQ(info.name, "demo_" + std::to_string(k));
    EXPECT_EQ(info.num_samples, demos[k].num_samples());
    ExpectSameDemo(demos[k], r.Read(k, true));
    const DemoRecord lean = r.Read(k);
    EXPECT_TRUE(lean.images.empty() && lean.arrays.empty());
    EXPECT_EQ(lean.states, demos[k].states);
  }
  EXPECT_THROW(r.Info(3), InputError);
}

TEST_F(DemoFileTest, NothingUnderTheFinalNameBeforeClose) {
  const auto path = dir_ / "demos.hdf5";
  {
    DemoWriter w(path, kEnvArgs);
    w.AddDemo(MakeDemo(0, 4));
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(w.partial_path()));
    // Flushed: a reader sees the demo while the writer still holds the file.
    const DemoReader r(w.partial_path());
    EXPECT_EQ(r.num_demos(), 1);
    EXPECT_EQ(r.total(), 4);
  }
  // Destroyed without Close: the partial file stays, complete up to the last demo.
  EXPECT_FALSE(std::filesystem::exists(path));
  const DemoReader r(path.string() + ".partial");
  EXPECT_EQ(r.num_demos(), 1);
  ExpectSameDemo(MakeDemo(0, 4), r.Read(0, true));
}

TEST_F(DemoFileTest, AKilledWriterLeavesTheFlushedDemosReadable) {
  const auto path = dir_ / "demos.hdf5";
  const pid_t pid = fork();
  if (pid == 0) {
    DemoWriter w(path, kEnvArgs);
    w.AddDemo(MakeDemo(0, 3));
    w.AddDemo(MakeDemo(1, 6));
    _exit(0);  // no destructor, no close: as if killed
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_FALSE(std::filesystem::exists(path));
  const DemoReader r(path.string() + ".partial");
  ASSERT_EQ(r.num_demos(), 2);
  EXPECT_EQ(r.total(), 9);
  ExpectSameDemo(MakeDemo(1, 6), r.Read(1, true));
}

TEST_F(DemoFileTest, InconsistentShapesAreRefusedNamingTheDataset) {
  DemoWriter w(dir_ / "bad.hdf5", kEnvArgs);
  auto expect = [&](DemoRecord d, const std::string& what) {
    const std::string msg = MessageOf([&] { w.AddDemo(d); });
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  };
  DemoRecord d = MakeDemo(0, 4);
  d.actions.push_back(1.0f);
  expect(d, "data/demo_0/actions:");
  d = MakeDemo(0, 4);
  d.states.pop_back();
  expect(d, "data/demo_0/states: 43 values, expected 44");
  d = MakeDemo(0, 4);
  d.dones.pop_back();
  expect(d, "data/demo_0/dones:");
  d = MakeDemo(0, 4);
  d.images["agentview_rgb"].rgb.resize(3 * kHeight * kWidth * 3);
  expect(d, "data/demo_0/obs/agentview_rgb:");
  d = MakeDemo(0, 4);
  d.arrays["ee_pos"].frame_shape = {4};
  expect(d, "data/demo_0/obs/ee_pos:");
  d = MakeDemo(0, 4);
  d.arrays["a/b"] = d.arrays["ee_pos"];
  expect(d, "bad obs name 'a/b'");
  expect(DemoRecord{}, "at least one step");
  EXPECT_EQ(w.num_demos(), 0);  // nothing half-written
  w.AddDemo(MakeDemo(0, 4));
  EXPECT_EQ(w.num_demos(), 1);
}

TEST_F(DemoFileTest, ReaderRefusesWhatIsNotADemoFile) {
  EXPECT_NE(MessageOf([&] { DemoReader r(dir_ / "missing.hdf5"); }).find("file not found"),
            std::string::npos);
  std::ofstream(dir_ / "junk.hdf5") << "not hdf5";
  EXPECT_NE(MessageOf([&] { DemoReader r(dir_ / "junk.hdf5"); }).find("not a readable HDF5 file"),
            std::string::npos);
}

TEST_F(DemoFileTest, UnwritablePathIsAnError) {
  EXPECT_THROW(DemoWriter(dir_ / "no_such_dir" / "demos.hdf5", kEnvArgs), Error);
}

// Writes the documented layout and runs scripts/inspect_demos.py on it.
TEST_F(DemoFileTest, InspectScriptAcceptsTheFileWithTheDocumentedKeys) {
  const auto path = dir_ / "demos.hdf5";
  DemoWriter w(path, kEnvArgs);
  w.AddDemo(MakeDemo(0, 5));
  w.AddDemo(MakeDemo(1, 3));
  w.Close();
  const auto script = RepoRoot() / "scripts" / "inspect_demos.py";
  const auto run = testing::RunProcess({kPython, script.string(), path.string(), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_TRUE(report["ok"].get<bool>()) << report["problems"].dump();
  EXPECT_EQ(report["num_demos"], 2);
  EXPECT_EQ(report["num_success"], 1);
  EXPECT_EQ(report["total"], 8);
  EXPECT_EQ(report["steps"]["min"], 3);
  EXPECT_EQ(report["steps"]["max"], 5);
  EXPECT_EQ(report["state_size"], kStateSize);
  EXPECT_EQ(report["env_args"]["env_name"], "pick_up_bowl");
  const auto& keys = report["keys"];
  auto expect_key = [&](const std::string& key, const std::string& shape,
                        const std::string& dtype) {
    ASSERT_TRUE(keys.contains(key)) << key;
    EXPECT_EQ(keys[key]["shape"], shape) << key;
    EXPECT_EQ(keys[key]["dtype"], dtype) << key;
  };
  expect_key("actions", "(T,7)", "float32");
  expect_key("states", "(T,11)", "float64");
  expect_key("rewards", "(T)", "uint8");
  expect_key("dones", "(T)", "uint8");
  expect_key("obs/agentview_rgb", "(T,4,6,3)", "uint8");
  expect_key("obs/eye_in_hand_axis_cue", "(T,4,6,3)", "uint8");
  expect_key("obs/ee_pos", "(T,3)", "float64");
  expect_key("obs/gripper_states", "(T,2)", "float64");
  expect_key("obs/joint_states", "(T,6)", "float64");
  expect_key("obs/agentview_intrinsics", "(T,3,3)", "float64");
  expect_key("obs/eye_in_hand_extrinsics", "(T,4,4)", "float64");
}

TEST_F(DemoFileTest, InspectScriptFlagsAMissingKey) {
  const auto path = dir_ / "demos.hdf5";
  DemoWriter w(path, kEnvArgs);
  DemoRecord d = MakeDemo(0, 5);
  d.arrays.erase("ee_ori");
  w.AddDemo(d);
  w.Close();
  const auto script = RepoRoot() / "scripts" / "inspect_demos.py";
  const auto run = testing::RunProcess({kPython, script.string(), path.string()});
  EXPECT_EQ(run.exit_code, 1) << run.out << run.err;
  EXPECT_NE(run.out.find("data/demo_0/obs/ee_ori: missing"), std::string::npos) << run.out;
}

// h5py sees RGB pixels where they were written: row 0 is the top row, channels in R, G, B
// order, and reads the h5py-style bool and the JSON string as Python values.
TEST_F(DemoFileTest, H5pyReadsPixelsAndAttributesAsWritten) {
  const auto path = dir_ / "demos.hdf5";
  DemoWriter w(path, kEnvArgs);
  w.AddDemo(MakeDemo(0, 2));
  w.Close();
  const std::string code =
      "import h5py, json, sys\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "d = f['data/demo_0']\n"
      "px = d['obs/agentview_rgb'][0, 0, " +
      std::to_string(kWidth - 1) +
      "]\n"
      "print(json.dumps({'pixel': [int(v) for v in px], 'success': "
      "type(d.attrs['success']).__name__,"
      " 'seed': int(d.attrs['seed']), 'env': json.loads(f['data'].attrs['env_args'])['seed'],"
      " 'chunks': list(d['obs/agentview_rgb'].chunks), 'compression': "
      "d['obs/agentview_rgb'].compression}))\n";
  const auto run = testing::RunProcess({kPython, "-c", code, path.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto r = nlohmann::json::parse(run.out);
  EXPECT_EQ(r["pixel"], nlohmann::json::array({255, 0, 0}));
  EXPECT_EQ(r["success"], "bool_");
  EXPECT_EQ(r["seed"], 1000);
  EXPECT_EQ(r["env"], 7);
  EXPECT_EQ(r["chunks"], nlohmann::json::array({1, kHeight, kWidth, 3}));
  EXPECT_EQ(r["compression"], "gzip");
}

// Float32 arrays (per-pixel rays), extra float64 demo attributes and data string attributes
// come back exactly, and h5py sees them with their documented dtype and chunking.
TEST_F(DemoFileTest, Float32ArraysAndExtraAttributesRoundTrip) {
  const auto path = dir_ / "demos.hdf5";
  DemoRecord d = MakeDemo(0, 3);
  Float32Sequence& rays = d.float32_arrays["agentview_plucker"];
  rays.frame_shape = {kHeight, kWidth, 6};
  for (int i = 0; i < 3 * kHeight * kWidth * 6; ++i) rays.values.push_back(1.0f / (i + 3));
  d.attributes["azimuth_offset_deg"] = -22.5;
  DemoWriter w(path, kEnvArgs);
  w.SetDataAttribute("cues", R"([{"name":"plucker","type":"plucker"}])");
  w.AddDemo(d);
  EXPECT_THROW(w.SetDataAttribute("env_args", "x"), InputError);
  w.Close();

  const DemoReader r(path);
  EXPECT_EQ(r.DataAttribute("cues").value(), R"([{"name":"plucker","type":"plucker"}])");
  EXPECT_FALSE(r.DataAttribute("nothing").has_value());
  const DemoRecord back = r.Read(0, true);
  ASSERT_EQ(back.float32_arrays.count("agentview_plucker"), 1u);
  EXPECT_EQ(back.float32_arrays.at("agentview_plucker").frame_shape, rays.frame_shape);
  EXPECT_EQ(back.float32_arrays.at("agentview_plucker").values, rays.values);
  EXPECT_EQ(back.arrays.count("agentview_plucker"), 0u);
  EXPECT_EQ(back.attributes.at("azimuth_offset_deg"), -22.5);
  EXPECT_EQ(back.attributes.size(), 1u);  // seed, success, num_samples are not float

  const std::string code =
      "import h5py, json, sys\n"
      "d = h5py.File(sys.argv[1], 'r')['data/demo_0']\n"
      "p = d['obs/agentview_plucker']\n"
      "print(json.dumps({'dtype': str(p.dtype), 'shape': list(p.shape), 'chunks': list(p.chunks),"
      " 'az': float(d.attrs['azimuth_offset_deg'])}))\n";
  const auto run = testing::RunProcess({kPython, "-c", code, path.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["dtype"], "float32");
  EXPECT_EQ(j["shape"], nlohmann::json::array({3, kHeight, kWidth, 6}));
  EXPECT_EQ(j["chunks"], nlohmann::json::array({1, kHeight, kWidth, 6}));
  EXPECT_EQ(j["az"], -22.5);

  DemoRecord bad = MakeDemo(1, 3);
  bad.float32_arrays["x"] = {{2}, {1.0f}};
  EXPECT_NE(MessageOf([&] {
              DemoWriter w2(dir_ / "bad.hdf5", kEnvArgs);
              w2.AddDemo(bad);
            }).find("obs/x"),
            std::string::npos);
}

}  // namespace
}  // namespace axisbench::io
