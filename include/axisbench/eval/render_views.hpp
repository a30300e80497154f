#pragma once
// `axisbench render`: one initial scene of a task written as PNG images.

#include <filesystem>
#include <string>
#include <vector>

namespace axisbench::eval {

struct RenderViewsOptions {
  double azimuth_offset_deg = 0.0;  // added to the task's front camera azimuth
  uint64_t seed = 0;                // initial placement drawn from the task's spawn regions
  int expert_steps = 0;             // first run the scripted expert this many control steps
  bool depth = false;               // also front_depth.png / wrist_depth.png (grey, near = light)
  bool segmentation = false;        // also front_seg.png / wrist_seg.png (one colour per body)
};

// Writes front.png, wrist.png, front_cue.png, wrist_cue.png, front_overlay.png (and the
// optional depth and segmentation images) into `out_dir` (created), returns the paths written.
std::vector<std::filesystem::path> RenderTaskViews(const std::filesystem::path& task_path,
                                                   const std::filesystem::path& out_dir,
                                                   const RenderViewsOptions& options);

}  // namespace axisbench::eval
