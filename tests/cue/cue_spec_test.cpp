#include "axisbench/cue/cue_spec.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/rng.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/cue/cue.hpp"
#include "axisbench/cue/plucker.hpp"
#include "axisbench/cue/trace.hpp"
#include "common/errors.hpp"

namespace axisbench::cue {
namespace {

using testing::MessageOf;

constexpr double kExact = 0.0;  // pure arithmetic on identical inputs, pixels

CueSpec Preset(const std::string& name) {
  auto s = BuiltinCue(name);
  EXPECT_TRUE(s.has_value()) << name;
  return *s;
}

TEST(CueSpecTest, PresetsRoundTripThroughJson) {
  for (const auto& name : BuiltinCueNames()) {
    const CueSpec s = Preset(name);
    EXPECT_EQ(s.name, name);
    const core::Json j = CueSpecToJson(s);
    EXPECT_EQ(ParseCueSpec(core::JsonPath(j, "test")), s) << j.dump();
    EXPECT_EQ(ParseCueSpec(core::JsonPath(core::Json(name), "test")), s);
  }
  EXPECT_EQ(DefaultCues().size(), 1u);
  EXPECT_EQ(DefaultCues()[0], Preset("axis_cue"));
  EXPECT_EQ(Preset("plucker").format().channels, 6);
  EXPECT_TRUE(Preset("reticle").needs().depth);
  EXPECT_TRUE(Preset("axis_overlay").needs().rgb);
  EXPECT_FALSE(Preset("axis_cue").needs().rgb);
  EXPECT_EQ(Preset("trace").needs().history, 10);
}

// Each ablation preset equals axis_cue but for the one setting it ablates.
TEST(CueSpecTest, AblationPresetsDifferFromAxisCueInExactlyOneSetting) {
  const CueSpec base = Preset("axis_cue");
  EXPECT_EQ(base.config_as<AxisCueConfig>(), AxisCueConfig{});
  EXPECT_EQ(base.config_as<AxisCueConfig>().anchor, CueAnchor::kEef);
  EXPECT_TRUE(base.config_as<AxisCueConfig>().normalize);
  EXPECT_EQ(base.config_as<AxisCueConfig>().inject, CueInject::kConcat);
  AxisCueConfig overlay = base.config_as<AxisCueConfig>(), center = base.config_as<AxisCueConfig>(), raw = base.config_as<AxisCueConfig>();
  overlay.inject = CueInject::kOverlay;
  center.anchor = CueAnchor::kCenter;
  raw.normalize = false;
  EXPECT_EQ(Preset("axis_overlay").config_as<AxisCueConfig>(), overlay);
  EXPECT_EQ(Preset("axis_center").config_as<AxisCueConfig>(), center);
  EXPECT_EQ(Preset("axis_raw").config_as<AxisCueConfig>(), raw);
  for (const char* n : {"axis_overlay", "axis_center", "axis_raw"}) {
    EXPECT_EQ(Preset(n).type, &AxisCueType());
  }
}

// ... and so do their pictures: same arrows but moved (center), lengthened (raw) or drawn on
// the RGB (overlay).
TEST(CueSpecTest, AblationPresetsChangeOnlyTheirPropertyOfTheDrawnCue) {
  core::Camera cam;
  cam.intrinsics = core::Intrinsics::FromVerticalFov(55.0, 128, 128);
  cam.X_WC = core::OrbitCamera({0.5, 0.0, 0.0}, 1.1, 15.0, 40.0);
  const Eigen::Vector3d p(0.42, 0.08, 0.12);
  const CueGeometry g0 = ComputeCueGeometry(cam, p, Preset("axis_cue").config_as<AxisCueConfig>());
  const CueGeometry gc = ComputeCueGeometry(cam, p, Preset("axis_center").config_as<AxisCueConfig>());
  const CueGeometry gr = ComputeCueGeometry(cam, p, Preset("axis_raw").config_as<AxisCueConfig>());
  EXPECT_GT((g0.origin_px - gc.origin_px).norm(), 5.0);
  EXPECT_EQ(gc.origin_px, Eigen::Vector2d(63.5, 63.5));
  EXPECT_EQ(gr.origin_px, g0.origin_px);
  bool raw_length_differs = false;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(g0.axes[k].status, AxisStatus::kDrawn);
    EXPECT_LE((gc.axes[k].direction - g0.axes[k].direction).norm(), kExact);
    EXPECT_LE((gr.axes[k].direction - g0.axes[k].direction).norm(), kExact);
    EXPECT_EQ(gc.axes[k].length_px, g0.axes[k].length_px);
    raw_length_differs = raw_length_differs || gr.axes[k].length_px != g0.axes[k].length_px;
  }
  EXPECT_TRUE(raw_length_differs);

  core::Image rgb(128, 128);
  core::Rng rng(3);
  for (auto& b : rgb.data) b = static_cast<uint8_t>(rng.Uniform(0, 255));
  CueInputs in;
  in.camera = cam;
  in.X_W_tcp.translation() = p;
  in.rgb = &rgb;
  CueOutput concat, overlay;
  ComputeCue(Preset("axis_cue"), in, &concat);
  ComputeCue(Preset("axis_overlay"), in, &overlay);
  int arrow_pixels = 0;
  for (size_t i = 0; i < rgb.data.size(); i += 3) {
    const bool on = concat.image.data[i] | concat.image.data[i + 1] | concat.image.data[i + 2];
    arrow_pixels += on;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(overlay.image.data[i + c], on ? concat.image.data[i + c] : rgb.data[i + c]);
    }
  }
  EXPECT_GT(arrow_pixels, 50);
}

TEST(CueSpecTest, ParsesCustomCuesAndNamesTheBadKey) {
  const core::Json list = core::Json::parse(R"([
      "plucker",
      {"name": "short_trace", "type": "trace", "length": 4, "rgb": [0, 255, 255]},
      {"name": "thin_axes", "type": "axis", "anchor": "center", "thickness_px": 1}])");
  const auto cues = ParseCueList(core::JsonPath(list, "t.json", "cues"));
  ASSERT_EQ(cues.size(), 3u);
  EXPECT_EQ(cues[1].config_as<TraceCueConfig>().length, 4);
  EXPECT_EQ(cues[1].config_as<TraceCueConfig>().rgb, (Rgb{0, 255, 255}));
  EXPECT_EQ(cues[2].config_as<AxisCueConfig>().anchor, CueAnchor::kCenter);
  EXPECT_EQ(cues[2].config_as<AxisCueConfig>().thickness_px, 1);
  for (const auto& c : cues) {
    EXPECT_EQ(ParseCueSpec(core::JsonPath(CueSpecToJson(c), "x")), c);
  }

  auto error = [](const char* text) {
    const core::Json j = core::Json::parse(text);
    return MessageOf([&] { ParseCueList(core::JsonPath(j, "t.json", "cues")); });
  };
  EXPECT_NE(error(R"(["nope"])").find("unknown built-in cue 'nope'"), std::string::npos);
  EXPECT_NE(error(R"([{"name": "a", "type": "laser"}])").find("cues[0].type"), std::string::npos);
  EXPECT_NE(error(R"([{"name": "a", "type": "trace", "lenght": 3}])").find("lenght"),
            std::string::npos);
  EXPECT_NE(error(R"([{"name": "a", "type": "trace", "length": 0}])").find("cues[0].length"),
            std::string::npos);
  EXPECT_NE(error(R"([{"name": "A/b", "type": "plucker"}])").find("cues[0].name"),
            std::string::npos);
  EXPECT_NE(error(R"(["trace", "trace"])").find("duplicate cue name 'trace'"), std::string::npos);
  EXPECT_NE(error(R"([{"name": "r", "type": "reticle", "open_rgb": [0, 300, 0]}])")
                .find("cues[0].open_rgb[1]"),
            std::string::npos);
}

TEST(CueSpecTest, PluckerSizeIsParsedValidatedAndRoundTripped) {
  EXPECT_EQ(Preset("plucker").config_as<PluckerCueConfig>().size_px, 0);  // the camera's resolution
  EXPECT_EQ(Preset("plucker_64").config_as<PluckerCueConfig>().size_px, 64);
  EXPECT_EQ(Preset("plucker_64").type, &PluckerCueType());
  EXPECT_EQ(CueSpecToJson(Preset("plucker_64"))["size_px"], 64);
  const core::Json list =
      core::Json::parse(R"([{"name": "rays_37", "type": "plucker", "size_px": 37},
                            {"name": "rays", "type": "plucker"}])");
  const auto cues = ParseCueList(core::JsonPath(list, "t.json", "cues"));
  EXPECT_EQ(cues[0].config_as<PluckerCueConfig>().size_px, 37);
  EXPECT_EQ(cues[1].config_as<PluckerCueConfig>().size_px, 0);
  for (const auto& c : cues) EXPECT_EQ(ParseCueSpec(core::JsonPath(CueSpecToJson(c), "x")), c);
  // Files of earlier versions list plucker without size_px: the camera's resolution.
  const core::Json old = core::Json::parse(R"({"name": "plucker", "type": "plucker"})");
  EXPECT_EQ(ParseCueSpec(core::JsonPath(old, "x")), Preset("plucker"));

  auto error = [](const char* text) {
    const core::Json j = core::Json::parse(text);
    return MessageOf([&] { ParseCueList(core::JsonPath(j, "t.json", "cues")); });
  };
  for (const char* bad : {R"([{"name": "p", "type": "plucker", "size_px": -1}])",
                          R"([{"name": "p", "type": "plucker", "size_px": 5000}])",
                          R"([{"name": "p", "type": "plucker", "size_px": 6.5}])",
                          R"([{"name": "p", "type": "plucker", "size_px": "64"}])"}) {
    EXPECT_NE(error(bad).find("cues[0].size_px"), std::string::npos) << bad << ": " << error(bad);
  }
  EXPECT_NE(error(R"([{"name": "p", "type": "plucker", "size": 64}])").find("size"),
            std::string::npos);
  CueSpec s = Preset("plucker_64");
  s.config_as<PluckerCueConfig>().size_px = -3;
  const std::string m = MessageOf([&] { ValidateCueSpec(s, "where"); });
  EXPECT_NE(m.find("where: size_px: value -3 out of range"), std::string::npos) << m;
  EXPECT_NE(BuiltinCueList().find("plucker, plucker_64"), std::string::npos);
}

TEST(CueSpecTest, SelectPrefersTheDefinedListThenPresets) {
  CueSpec mine = Preset("trace");
  mine.config_as<TraceCueConfig>().length = 3;
  const auto picked = SelectCues({"trace", "plucker"}, {mine});
  ASSERT_EQ(picked.size(), 2u);
  EXPECT_EQ(picked[0].config_as<TraceCueConfig>().length, 3);
  EXPECT_EQ(picked[1], Preset("plucker"));
  EXPECT_NE(MessageOf([] { SelectCues({"laser"}, {}); }).find("unknown cue 'laser'"),
            std::string::npos);
  EXPECT_NE(MessageOf([] { SelectCues({"trace", "trace"}, {}); }).find("twice"), std::string::npos);
  EXPECT_EQ(SplitCueNames("a,b_c", "--cues"), (std::vector<std::string>{"a", "b_c"}));
  EXPECT_NE(MessageOf([] { SplitCueNames("a,,b", "--cues"); }).find("--cues"), std::string::npos);
}

}  // namespace
}  // namespace axisbench::cue
