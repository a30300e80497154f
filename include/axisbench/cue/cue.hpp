#pragma once
// One cue of one view computed from plain inputs: the camera the view exports (K, T_cw, with
// the episode's calibration error already applied), the TCP pose and gripper opening, and
// where the cue type needs them the view's RGB, its depth and the TCP's recent positions.
// A pure function of these inputs: the same inputs give the same bytes.

#include <span>
#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/cue/cue_spec.hpp"

namespace axisbench::cue {

struct CueInputs {
  core::Camera camera;                          // the cue's camera (perturbed if asked)
  core::Pose X_W_tcp = core::Pose::Identity();  // TCP pose in the base frame
  double gripper_opening = 1.0;                 // 0 closed .. 1 fully open
  const core::Image* rgb = nullptr;             // the view's RGB (overlay cues)
  // The view's metric depth (camera z, m), H x W row-major, render::kBackgroundDepth (0) where
  // nothing is drawn (reticle). Rendered with the true camera, like the RGB.
  std::span<const float> depth;
  // TCP positions (base frame, m) of the recent control steps, oldest first, the current step
  // last (trace; at least one).
  std::span<const Eigen::Vector3d> tcp_history;
};

// One frame of one cue; which member holds it follows from the spec's format (cue_type.hpp).
struct CueOutput {
  core::Image image;          // uint8 cues: H x W x 3, the view's size
  std::vector<float> values;  // float32 cues: values_height x values_width x channels, row-major
  int values_width = 0;       // the grid `values` covers (the view's size, or the cue's own)
  int values_height = 0;

  // (height, width, channels) of the frame `spec` produced into this output: a cue's size may
  // differ from the view's (plucker with size_px), so consumers take it from here.
  std::vector<int> FrameShape(const CueSpec& spec) const;
};

// Computes `spec` into `out` (buffers reused) through its type's row. Throws InputError if an
// input the type needs is missing or of the wrong size (the spec was validated when made).
void ComputeCue(const CueSpec& spec, const CueInputs& inputs, CueOutput* out);

// The picture of a computed frame that `axisbench render` writes: the row's preview (plucker:
// its direction image), else the uint8 image itself.
void CuePreview(const CueSpec& spec, const CueOutput& output, core::Image* preview);

}  // namespace axisbench::cue
