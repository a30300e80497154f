// `axisbench bench render`: observations per second (front + wrist RGB and both cues).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/bench/observation.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterBenchRender(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "render", "observations per second: front + wrist RGB plus each view's cues");
  auto opts = std::make_shared<bench::ObservationBenchOptions>();
  auto json = std::make_shared<bool>(false);
  auto size = std::make_shared<int>(256);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->add_option("--size", *size, "width and height of both views, pixels")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--observations", opts->timing.observations, "observations per repeat")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--repeats", opts->timing.repeats, "repeats (the median is reported)")
      ->check(CLI::PositiveNumber);
  auto cues = std::make_shared<std::string>("axis_cue");
  cmd->add_option("--cues", *cues,
                  "cues computed per view, NAME[,NAME...] of the presets, or 'all' (every "
                  "built-in: " + cue::BuiltinCueList() + ")");
  cmd->callback([opts, json, size, cues] {
    opts->width = opts->height = *size;
    opts->cues = cue::SelectCues(
        *cues == "all" ? cue::BuiltinCueNames() : cue::SplitCueNames(*cues, "--cues"), {});
    std::string cue_names;
    bool depth = false;
    for (const auto& c : opts->cues) {
      cue_names += (cue_names.empty() ? "" : ",") + c.name;
      depth = depth || c.needs().depth;
    }
    const bench::ObservationBenchResult r = bench::BenchObservations(*opts);
    const char* threads = std::getenv("LP_NUM_THREADS");
    if (*json) {
      nlohmann::json j = {{"benchmark", "render"},
                          {"observations_per_s", r.render.observations_per_s},
                          {"renders_per_s", r.render.renders_per_s},
                          {"ms_per_observation", r.render.ms_per_observation},
                          {"settings",
                           {{"width", opts->width},
                            {"height", opts->height},
                            {"views", r.render.views},
                            {"cues", cue_names},
                            {"depth", depth},
                            {"shapes", r.shapes},
                            {"triangles", r.render.triangles},
                            {"observations", r.render.observations},
                            {"repeats", opts->timing.repeats},
                            {"device", r.device},
                            {"LP_NUM_THREADS", threads ? threads : "unset"}}}};
      std::cout << j.dump() << "\n";
      return;
    }
    std::printf("render benchmark (%d views %dx%d RGB + cues %s, %d shapes / %zu triangles, %s, "
                "LP_NUM_THREADS=%s, median of %d x %d)\n",
                r.render.views, opts->width, opts->height, cue_names.c_str(), r.shapes,
                r.render.triangles,
                r.device.c_str(), threads ? threads : "unset", opts->timing.repeats,
                r.render.observations);
    std::printf("  observations/s   %10.1f\n  ms/observation   %10.2f\n",
                r.render.observations_per_s, r.render.ms_per_observation);
  });
}

}  // namespace axisbench::app
