#include "axisbench/rollout/render_views.hpp"

#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/cue/png.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::rollout {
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
  sim::World world(task::MakeWorldSpec(task),
                   task::SimPlacement(task, task::SampleInitialPlacement(task, rng)));
  if (options.expert_steps < 0) throw InputError("--expert-steps must be >= 0");
  ObservationConfig config;
  config.cue_list = options.cues ? cue::SelectCues(*options.cues, task.cues) : task.cues;
  Observer observer(task, world.model().VisualModel(), config);
  observer.SetEpisode(options.azimuth_offset_deg, {}, options.seed);
  if (options.expert_steps > 0) {
    ExpertPolicy expert(task, world, options.seed);
    EpisodeOptions eo;
    eo.max_steps = options.expert_steps;
    eo.build_observation = false;
    eo.stop_at_success = false;
    RunEpisode(world, observer, expert, task, eo);
  }
  const Frame& f = observer.Observe(world);

  std::filesystem::create_directories(out_dir);
  std::vector<std::filesystem::path> written;
  auto write = [&](const core::Image& img, const char* name) {
    written.push_back(out_dir / name);
    cue::WritePng(img, written.back());
  };
  write(f.front.rgb, "front.png");
  write(f.wrist.rgb, "wrist.png");
  const auto& cues = observer.cues();
  for (const auto& [view, name] : {std::pair{&f.front, "front"}, std::pair{&f.wrist, "wrist"}}) {
    for (size_t i = 0; i < cues.size(); ++i) {
      const std::string file = std::string(name) + "_" + cues[i].name + ".png";
      core::Image preview;  // the row's picture of the frame (plucker: its directions)
      cue::CuePreview(cues[i], view->cues[i], &preview);
      write(preview, file.c_str());
    }
  }
  if (!options.cues) {
    for (size_t i = 0; i < cues.size(); ++i) {
      if (cues[i].format().dtype != cue::CueDtype::kUint8) continue;
      write(f.front.cues[i].image, "front_cue.png");
      write(f.wrist.cues[i].image, "wrist_cue.png");
      break;
    }
    const auto overlay = cue::BuiltinCue("axis_overlay")->config_as<cue::AxisCueConfig>();
    write(cue::MakeAxisCue(f.front.cue_camera, f.ee_pos, overlay, &f.front.rgb).image,
          "front_overlay.png");
  }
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

}  // namespace axisbench::rollout
