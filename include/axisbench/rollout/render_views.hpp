#pragma once
// `axisbench render`: one initial scene of a task written as PNG images.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace axisbench::rollout {

struct RenderViewsOptions {
  double azimuth_offset_deg = 0.0;  // added to the task's front camera azimuth
  uint64_t seed = 0;                // initial placement drawn from the task's spawn regions
  bool depth = false;               // also front_depth.png / wrist_depth.png (grey, near = light)
  bool segmentation = false;        // also front_seg.png / wrist_seg.png (one colour per body)
  // Cues drawn (names among the task's cues and the built-in presets); nullopt: the task's.
  std::optional<std::vector<std::string>> cues;
  // Control steps the scripted expert runs before the picture (observed every step, so the
  // trace shows its last steps and the gripper has moved); 0: the initial scene.
  int expert_steps = 0;
};

// Writes front.png, wrist.png and <view>_<name>.png for each cue (view: front, wrist; plucker
// as its ray directions in colour, cue::PluckerDirectionImage); without `cues` also
// front_cue.png / wrist_cue.png (the first image cue) and front_overlay.png (AxisGuide drawn
// on the front RGB); and the optional depth and segmentation images, into `out_dir`
// (created). Returns the paths written.
std::vector<std::filesystem::path> RenderTaskViews(const std::filesystem::path& task_path,
                                                   const std::filesystem::path& out_dir,
                                                   const RenderViewsOptions& options);

}  // namespace axisbench::rollout
