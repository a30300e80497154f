#pragma once
// A small suite (two tasks, every axis) written into a temporary directory per test: the
// fixture of the suite layer's tests.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "axisbench/core/json.hpp"

namespace axisbench::suite {

inline core::Json SmallSuite() {
  return core::Json::parse(R"({
    "name": "small", "description": "a test suite", "seed": 7,
    "protocol": {"control_hz": 10, "image_size": [256, 256], "views": ["front", "wrist"],
                 "cues": ["axis_cue"], "cameras": true, "replan_steps": 4,
                 "max_steps": {"pick_up_bowl": 30, "open_drawer": 30}},
    "axes": {
      "viewpoint": {"tasks": ["pick_up_bowl"], "azimuth_offsets_deg": [-40, 40], "episodes": 2},
      "nominal": {"tasks": ["pick_up_bowl", "open_drawer"], "episodes": 3},
      "position": {"tasks": ["pick_up_bowl"], "episodes": 4, "workspace_center": [0.5, 0.0],
                   "workspace_extent": [0.5, 0.7], "region_margin": 0.03},
      "calibration": {"tasks": ["pick_up_bowl"], "episodes": 2,
                      "levels": [{"rotation_deg": 6, "translation_cm": 3},
                                 {"focal_pct": 10, "principal_px": 10}]}},
    "aggregation": {"headline": "mean_of_axes",
                    "axes": ["nominal", "position", "viewpoint", "calibration"],
                    "underpowered_halfwidth": 0.1}})");
}

class SuiteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("axisbench_suite_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    file_ = dir_ / "small.json";
    Write(file_, SmallSuite().dump(2));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  static void Write(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p) << text;
  }
  static std::string Read(const std::filesystem::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  std::filesystem::path dir_, file_;
};

}  // namespace axisbench::suite
