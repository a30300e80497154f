#pragma once
// What a run's report.html and a comparison's compare.html show, laid out with io::HtmlPage
// (self-contained: heatmaps embedded, videos referenced relative to the page).

#include <filesystem>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::score {

struct PageImage {
  std::string caption;
  std::filesystem::path png;
};

struct PageVideo {
  const core::Json* episode = nullptr;  // its record from episodes.jsonl (the caller's)
  std::string src;     // the MP4 file, relative to the page
};

// report.html of `report` (BuildReport's JSON with expected_episodes): the headline success
// rate with its 95% Wilson interval, the task, sweep and policy, in-distribution vs novel, per
// azimuth and per perturbation level (tables and bar charts), the stage funnel (each stage's
// rate and its rate given the stage before, per split and azimuth, with intervals), the success
// `heatmaps` and the `stage_heatmaps`, the failure `videos`, timings and policy latency
// percentiles, error examples. Throws Error if a heatmap cannot be read or the page cannot be
// written.
void WriteReportPage(const core::Json& report, const std::vector<PageImage>& heatmaps,
                     const std::vector<PageImage>& stage_heatmaps,
                     const std::vector<PageVideo>& videos, const std::filesystem::path& html);

struct ComparedRun {
  std::string label;   // how the page names it, e.g. its directory
  const core::Json* report = nullptr;  // BuildReport's JSON of its episodes (the caller's)
};

// compare.html: both runs' task, sweep and policy, a side-by-side table (overall,
// in-distribution, novel, per azimuth, per perturbation level: A, B, B - A in percentage
// points), bar charts of both, and the B - A `difference_heatmaps`.
void WriteComparisonPage(const ComparedRun& a, const ComparedRun& b,
                         const std::vector<PageImage>& difference_heatmaps,
                         const std::filesystem::path& html);

}  // namespace axisbench::score
