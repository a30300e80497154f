// `axisbench render`: a task's initial scene from the front and wrist cameras, with cues.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/rollout/render_views.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterRender(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "write a task's views and cues as PNGs");
  auto task = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto opts = std::make_shared<rollout::RenderViewsOptions>();
  cmd->add_option("--task", *task, "task file (tasks/*.json)")->required();
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->add_option("--azimuth-deg", opts->azimuth_offset_deg,
                  "front camera azimuth offset from the task's, degrees");
  cmd->add_option("--seed", opts->seed, "seed of the initial placement");
  cmd->add_option("--expert-steps", opts->expert_steps,
                  "run the scripted expert this many control steps before rendering")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--depth", opts->depth, "also write depth images");
  cmd->add_flag("--segmentation", opts->segmentation, "also write segmentation images");
  auto cues = std::make_shared<std::string>();
  cmd->add_option("--cues", *cues,
                  "cues to draw, NAME[,NAME...] (the task's cues and the presets: " +
                      cue::BuiltinCueList() + "): <view>_<name>.png each");
  cmd->callback([task, out, opts, cues] {
    if (!cues->empty()) opts->cues = cue::SplitCueNames(*cues, "--cues");
    for (const auto& p : rollout::RenderTaskViews(*task, *out, *opts)) {
      std::printf("%s\n", p.c_str());
    }
  });
}

}  // namespace axisbench::app
