// A cue type that exists only in this test, made known by one row (DotCueType below), and
// followed through everything the table feeds: task JSON parsing, CueSpecToJson round trip,
// the Observer on a real task world with EGL rendering, the HDF5 `cues` attribute with its
// format (through GenerateDemos, the existing writer), the policy observation delivered to
// the real scripts/serve_policy.py over loopback, and `axisbench render`'s preview.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/cue/cue.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/cue/png.hpp"
#include "axisbench/demo/demo.hpp"
#include "axisbench/io/demo_file.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/policy/remote_policy.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/rollout/render_views.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/task_spec.hpp"
#include "common/errors.hpp"

namespace axisbench::demo {

using rollout::Frame;
using rollout::Observer;
using rollout::RenderTaskViews;
using rollout::RenderViewsOptions;
using rollout::View;

namespace {

namespace fs = std::filesystem;
using testing::MessageOf;

constexpr int kImageSize = 48;  // pixels: the task's views, small to keep the demo quick

// The test's cue: a filled square of half-size radius_px at the TCP's pixel, on black.
struct DotCueConfig {
  int radius_px = 3;
  cue::Rgb rgb = {255, 0, 255};

  bool operator==(const DotCueConfig&) const = default;
};

void DrawDot(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp, const DotCueConfig& c,
             core::Image* out) {
  out->Resize(camera.intrinsics.width, camera.intrinsics.height);
  std::fill(out->data.begin(), out->data.end(), uint8_t{0});
  const auto px = camera.Project(p_W_tcp);
  if (!px) return;
  const long u0 = std::lround(px->x()), v0 = std::lround(px->y());
  for (long v = v0 - c.radius_px; v <= v0 + c.radius_px; ++v) {
    for (long u = u0 - c.radius_px; u <= u0 + c.radius_px; ++u) {
      if (u < 0 || v < 0 || u >= out->width || v >= out->height) continue;
      uint8_t* p = out->Pixel(static_cast<int>(u), static_cast<int>(v));
      for (int k = 0; k < 3; ++k) p[k] = c.rgb[k];
    }
  }
}

// The one place the dot type is made known: its row.
const cue::CueType& DotCueType() {
  static const cue::CueType& row = [] () -> const cue::CueType& {
    cue::TypedCueType<DotCueConfig> t;
    t.name = "dot";
    t.presets = {{"dot", DotCueConfig{}}};
    auto check = [](const DotCueConfig& c, const std::function<void(const std::string&)>& fail) {
      if (c.radius_px < 0 || c.radius_px > 50) {
        fail("radius_px must be in [0, 50], got " + std::to_string(c.radius_px));
      }
    };
    t.parse = [check](const core::JsonPath& j) {
      j.RequireKeys({"name", "type", "format", "radius_px"});
      DotCueConfig c;
      c.radius_px = j.IntOr("radius_px", c.radius_px);
      check(c, [&](const std::string& m) { j["radius_px"].Fail(m); });
      return c;
    };
    t.write = [](const DotCueConfig& c, core::Json* j) { (*j)["radius_px"] = c.radius_px; };
    t.validate = [check](const DotCueConfig& c, const std::string& where) {
      check(c, [&](const std::string& m) { throw InputError(where + ": " + m); });
    };
    t.format = [](const DotCueConfig&) {
      return cue::CueFormat{cue::CueDtype::kUint8, 3, cue::CueKind::kImage};
    };
    t.needs = [](const DotCueConfig&) { return cue::CueNeeds{}; };
    t.compute = [](const DotCueConfig& c, const cue::CueInputs& in, cue::CueOutput* out) {
      DrawDot(in.camera, in.X_W_tcp.translation(), c, &out->image);
    };
    return cue::RegisterCueType(cue::MakeCueType(std::move(t)));
  }();
  return row;
}

class CueTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    DotCueType();
    dir_ = fs::temp_directory_path() / ("axb_cue_table_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // pick_up_bowl at kImageSize, its cue list naming a dot of radius 2 besides axis_cue.
  core::Json TaskJson() const {
    core::Json j = core::ReadJsonFile(core::ResolveResource("tasks/pick_up_bowl.json"));
    for (const char* view : {"front", "wrist"}) {
      j["cameras"][view]["width"] = kImageSize;
      j["cameras"][view]["height"] = kImageSize;
    }
    j["cues"] = core::Json::parse(R"(["axis_cue", {"name": "dot2", "type": "dot", "radius_px": 2}])");
    return j;
  }
  fs::path WriteTask() const {
    const fs::path path = dir_ / "dot_task.json";
    core::WriteJsonFile(path, TaskJson());
    return path;
  }
  fs::path dir_;
};

TEST_F(CueTableTest, ParsedFromATaskWrittenBackAndItsFormatKnown) {
  const task::TaskSpec task = task::ParseTask(TaskJson(), "dot_task.json");
  ASSERT_EQ(task.cues.size(), 2u);
  const cue::CueSpec& dot = task.cues[1];
  EXPECT_EQ(dot.name, "dot2");
  EXPECT_EQ(dot.type, &DotCueType());
  EXPECT_EQ(dot.config_as<DotCueConfig>().radius_px, 2);
  EXPECT_EQ(dot.needs(), cue::CueNeeds{});

  const core::Json written = cue::CueSpecToJson(dot);
  EXPECT_EQ(written, core::Json::parse(R"({"name": "dot2", "type": "dot", "radius_px": 2})"));
  EXPECT_EQ(cue::ParseCueSpec(core::JsonPath(written, "x")), dot);
  const core::Json record = cue::CueRecordJson(dot);
  EXPECT_EQ(record["format"],
            core::Json::parse(R"({"dtype": "uint8", "channels": 3, "kind": "image"})"));
  EXPECT_EQ(cue::ParseCueSpec(core::JsonPath(record, "x")), dot);
  // Its preset is a built-in name like the others, and MakeCueSpec finds its row by config.
  EXPECT_EQ(*cue::BuiltinCue("dot"), cue::MakeCueSpec("dot", DotCueConfig{}));
  EXPECT_NE(cue::BuiltinCueList().find("plucker_64, dot"), std::string::npos);

  auto error = [](const char* text) {
    const core::Json j = core::Json::parse(text);
    return MessageOf([&] { cue::ParseCueList(core::JsonPath(j, "t.json", "cues")); });
  };
  EXPECT_NE(error(R"([{"name": "d", "type": "dot", "radius": 2}])").find("radius"),
            std::string::npos);
  EXPECT_NE(error(R"([{"name": "d", "type": "dot", "radius_px": 99}])").find("cues[0].radius_px"),
            std::string::npos);
  EXPECT_NE(error(R"([{"name": "d", "type": "dot", "format": {"dtype": "float32"}}])")
                .find("cues[0].format"),
            std::string::npos);
  EXPECT_NE(error(R"([{"name": "d", "type": "laser"}])").find("dot"), std::string::npos);
  // A second row of the same name is refused.
  cue::CueType twin = DotCueType();
  EXPECT_THROW(cue::RegisterCueType(twin), InputError);
}

TEST_F(CueTableTest, ComputedByTheObserverAndDeliveredToAPolicyServer) {
  const task::TaskSpec task = task::ParseTask(TaskJson(), "dot_task.json");
  sim::World world(task::MakeWorldSpec(task),
                   task::SimPlacement(task, task::DefaultPlacement(task)));
  Observer observer(task, world.model().VisualModel());  // the task's cues: axis_cue, dot2
  ASSERT_EQ(observer.CueIndex("dot2"), 1);
  const Frame& f = observer.Observe(world);
  for (const View* v : {&f.front, &f.wrist}) {
    core::Image expected;
    DrawDot(v->cue_camera, f.ee_pos, task.cues[1].config_as<DotCueConfig>(), &expected);
    EXPECT_TRUE(v->cues[1].image == expected);
  }
  int lit = 0;
  for (uint8_t b : f.front.cues[1].image.data) lit += b != 0;
  EXPECT_GT(lit, 0);  // the TCP is in the front view at the start

  const policy::Map obs = observer.ToPolicyObservation(f, world);
  for (const char* key : {"observation/image_dot2", "observation/wrist_image_dot2"}) {
    const auto& a = obs.at(key).AsNdArray();
    EXPECT_EQ(a.dtype, "|u1") << key;
    EXPECT_EQ(a.shape, (std::vector<int64_t>{kImageSize, kImageSize, 3})) << key;
  }

  // Through the wire to the real server, which writes what it received.
  const fs::path keys = dir_ / "keys.json";
  policy::LocalServerOptions options;
  options.args = {"--policy", "zero", "--record-keys", keys.string()};
  policy::LocalPolicyServer server(options);
  policy::RemotePolicy remote(server.url());
  remote.Act(obs);
  const core::Json received = core::ReadJsonFile(keys);
  for (const char* key : {"observation/image_dot2", "observation/wrist_image_dot2"}) {
    EXPECT_EQ(received.at(key).at("dtype"), "|u1") << key;
    EXPECT_EQ(received.at(key).at("shape"),
              core::Json::parse("[" + std::to_string(kImageSize) + ", " +
                                std::to_string(kImageSize) + ", 3]"))
        << key;
  }
}

TEST_F(CueTableTest, RecordedInHdf5WithItsFormatAndPreviewedByRender) {
  DemoOptions o;
  o.task = WriteTask();
  o.episodes = 1;
  o.seed = 2;
  o.progress = false;
  o.cues = std::vector<std::string>{"dot2", "plucker_64"};
  o.out = dir_ / "dot.hdf5";
  GenerateDemos(o);
  const io::DemoReader reader(o.out);
  const core::Json listed = core::Json::parse(reader.DataAttribute("cues").value());
  EXPECT_EQ(listed, core::Json::parse(R"([
      {"name": "dot2", "type": "dot", "radius_px": 2,
       "format": {"dtype": "uint8", "channels": 3, "kind": "image"}},
      {"name": "plucker_64", "type": "plucker", "size_px": 64,
       "format": {"dtype": "float32", "channels": 6, "kind": "rays"}}])"));
  // The attribute reads back as a cue list (what `axisbench cues` does with it).
  const auto back = cue::ParseCueList(core::JsonPath(listed, "dot.hdf5: data.cues"));
  EXPECT_EQ(back[0], cue::ParseCueSpec(core::JsonPath(TaskJson()["cues"][1], "x")));
  ASSERT_EQ(reader.num_demos(), 1);
  const io::DemoRecord d = reader.Read(0, true);
  for (const char* view : {kFrontDatasetView, kWristDatasetView}) {
    const auto& img = d.images.at(std::string(view) + "_dot2");
    EXPECT_EQ(img.frames(), d.num_samples());
    EXPECT_EQ(img.width, kImageSize);
  }

  // `axisbench render --cues dot2`: the preview of a uint8 cue is its image.
  RenderViewsOptions r;
  r.cues = std::vector<std::string>{"dot2"};
  const auto written = RenderTaskViews(o.task, dir_ / "render", r);
  const fs::path png = dir_ / "render" / "front_dot2.png";
  EXPECT_NE(std::find(written.begin(), written.end(), png), written.end());
  const core::Image preview = cue::ReadPng(png);
  EXPECT_EQ(preview.width, kImageSize);
  int dot_pixels = 0, other_pixels = 0;
  for (size_t i = 0; i < preview.data.size(); i += 3) {
    const cue::Rgb px = {preview.data[i], preview.data[i + 1], preview.data[i + 2]};
    if (px == DotCueConfig{}.rgb) {
      ++dot_pixels;
    } else if (px != cue::Rgb{0, 0, 0}) {
      ++other_pixels;
    }
  }
  EXPECT_GT(dot_pixels, 0);
  EXPECT_LE(dot_pixels, 25);  // at most the 5 x 5 square of radius 2
  EXPECT_EQ(other_pixels, 0);
}

}  // namespace
}  // namespace axisbench::demo
