#include "axisbench/eval/render_views.hpp"

#include <algorithm>
#include <cmath>

#include "axisbench/core/rng.hpp"
#include "axisbench/cue/png.hpp"
#include "axisbench/eval/observer.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/task/expert.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::eval {
namespace {

core::Image DepthImage(const render::RenderOutput& out) {
  core::Image img(out.rgb.width, out.rgb.height);
  float lo = 1e30f, hi = 0.0f;
  for (float d : out.depth) {
    if (d == render::kBackgroundDepth) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  for (size_t i = 0; i < out.depth.size(); ++i) {
    const float d = out.depth[i];
    const uint8_t g = d == render::kBackgroundDepth
                          ? 0
                          : static_cast<uint8_t>(255.0f - 200.0f * (d - lo) / std::max(hi - lo, 1e-6f));
    img.data[3 * i] = img.data[3 * i + 1] = img.data[3 * i + 2] = g;
  }
  return img;
}

core::Image SegmentationImage(const render::RenderOutput& out) {
  core::Image img(out.rgb.width, out.rgb.height);
  for (size_t i = 0; i < out.segmentation.size(); ++i) {
    const uint32_t id = static_cast<uint32_t>(out.segmentation[i]);
    if (id == 0) continue;
    // A fixed, well-spread colour per id (golden-ratio hue steps).
    const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;
    const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
    const double rgb[6][3] = {{1, x, 0}, {x, 1, 0}, {0, 1, x}, {0, x, 1}, {x, 0, 1}, {1, 0, x}};
    for (int c = 0; c < 3; ++c) img.data[3 * i + c] = static_cast<uint8_t>(40 + 215 * rgb[static_cast<int>(h)][c]);
  }
  return img;
}

}  // namespace

std::vector<std::filesystem::path> RenderTaskViews(const std::filesystem::path& task_path,
                                                   const std::filesystem::path& out_dir,
                                                   const RenderViewsOptions& options) {
  const task::TaskSpec task = task::LoadTask(task_path);
  core::Rng rng = core::Rng::ForEpisode(options.seed, 0);
  sim::World world(task::MakeWorldSpec(task, task::SampleInitialPlacement(task, rng)));
  if (options.expert_steps > 0) {  // a frame in the middle of a demonstration
    task::Expert expert(task, rng.NextU64());
    for (int k = 0; k < options.expert_steps; ++k) world.Step(expert.Act(world));
  }
  Observer observer(task, world);
  observer.SetEpisode(options.azimuth_offset_deg, {}, options.seed);
  const Frame& f = observer.Observe(world);

  std::filesystem::create_directories(out_dir);
  std::vector<std::filesystem::path> written;
  auto write = [&](const core::Image& img, const char* name) {
    written.push_back(out_dir / name);
    cue::WritePng(img, written.back());
  };
  write(f.front.rgb, "front.png");
  write(f.wrist.rgb, "wrist.png");
  write(f.front.cue, "front_cue.png");
  write(f.wrist.cue, "wrist_cue.png");
  cue::CueConfig overlay = observer.config().cue;
  overlay.inject = cue::CueInject::kOverlay;
  write(cue::MakeAxisCue(f.front.cue_camera, f.ee_pos, overlay, &f.front.rgb).image,
        "front_overlay.png");
  if (options.depth || options.segmentation) {
    Observer& obs = observer;
    const auto front = obs.RenderWithDepth(world, f.front.camera);
    const auto wrist = obs.RenderWithDepth(world, f.wrist.camera);
    if (options.depth) {
      write(DepthImage(front), "front_depth.png");
      write(DepthImage(wrist), "wrist_depth.png");
    }
    if (options.segmentation) {
      write(SegmentationImage(front), "front_seg.png");
      write(SegmentationImage(wrist), "wrist_seg.png");
    }
  }
  return written;
}

}  // namespace axisbench::eval
