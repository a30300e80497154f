#include "axisbench/cue/cue.hpp"

#include "axisbench/core/error.hpp"

namespace axisbench::cue {

void ComputeCue(const CueSpec& spec, const CueInputs& in, CueOutput* out) {
  AXB_CHECK(out != nullptr, "ComputeCue needs an output");
  spec.row().compute(spec.config, in, out);
}

void CuePreview(const CueSpec& spec, const CueOutput& output, core::Image* preview) {
  AXB_CHECK(preview != nullptr, "CuePreview needs an output");
  if (spec.row().preview) {
    spec.row().preview(spec.config, output, preview);
  } else {
    *preview = output.image;
  }
}

std::vector<int> CueOutput::FrameShape(const CueSpec& spec) const {
  const CueFormat f = spec.format();
  if (f.dtype == CueDtype::kFloat32) return {values_height, values_width, f.channels};
  return {image.height, image.width, f.channels};
}

}  // namespace axisbench::cue
