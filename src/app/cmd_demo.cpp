// `axisbench demo`, `axisbench replay` and `axisbench bench demo`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "axisbench/core/error.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/demo/demo.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "record scripted-expert demonstrations to HDF5");
  auto o = std::make_shared<demo::DemoOptions>();
  auto task = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto cues = std::make_shared<std::string>();
  auto azimuths = std::make_shared<std::string>();
  auto facts = std::make_shared<std::string>();
  cmd->add_option("--task", *task, "task file")->required();
  cmd->add_option("--cues", *cues,
                  "cues to record, NAME[,NAME...] (the task's cues and the presets: " +
                      cue::BuiltinCueList() + "; default: the task's list)");
  cmd->add_option("--azimuths", *azimuths,
                  "front-camera azimuth offsets A[,B...] in degrees; episode i uses the "
                  "(i mod count)-th (default 0)");
  cmd->add_option("--episodes", o->episodes, "episodes to run")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "seed of the run");
  cmd->add_option("--out", *out, "output HDF5 file")->required();
  cmd->add_option("--facts", *facts,
                  "also write the run's facts as JSON to this file: episodes, kept, failed, the "
                  "expert's success k/n with its 95% Wilson interval, demos/min, wall time");
  cmd->add_option("--workers", o->workers, "worker processes")->check(CLI::PositiveNumber);
  cmd->add_flag("--keep-failed", o->keep_failed, "also store failed episodes");
  cmd->add_flag("--quiet", *quiet, "no progress line");
  cmd->callback([=] {
    o->task = *task;
    o->out = *out;
    o->progress = !*quiet;
    if (!cues->empty()) o->cues = cue::SplitCueNames(*cues, "--cues");
    if (!azimuths->empty()) o->azimuths_deg = ParseNumberList(*azimuths, "--azimuths");
    const demo::DemoSummary s = demo::GenerateDemos(*o);
    std::printf("demo: %d episodes, %d kept, %d failed, %.1f demos/min -> %s\n", s.attempted,
                s.kept, s.failed, s.demos_per_min(), out->c_str());
    if (!facts->empty()) core::WriteJsonFile(*facts, s.ToJson());
  });
}

void RegisterCues(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "cues", "copy a demonstration file with cue arrays added, re-rendered from its states");
  auto o = std::make_shared<demo::AddCuesOptions>();
  auto demos = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto cues = std::make_shared<std::string>();
  cmd->add_option("--demos", *demos, "input HDF5 file (only read)")->required();
  cmd->add_option("--cues", *cues,
                  "cues to add or replace, NAME[,NAME...] (the file's, its task's and the "
                  "presets: " + cue::BuiltinCueList() + ")")
      ->required();
  cmd->add_option("--out", *out, "output HDF5 file (a new copy)")->required();
  cmd->callback([=] {
    o->demos = *demos;
    o->out = *out;
    o->cues = cue::SplitCueNames(*cues, "--cues");
    const demo::AddCuesSummary s = demo::AddCuesToDemos(*o);
    std::printf("cues: %d demos, %d frames, %s added -> %s\n", s.demos, s.frames, cues->c_str(),
                out->c_str());
  });
}

void RegisterReplay(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "replay a stored demonstration and check it");
  auto file = std::make_shared<std::string>();
  auto k = std::make_shared<int>(0);
  cmd->add_option("file", *file, "demonstration HDF5 file")->required();
  cmd->add_option("--demo", *k, "demo index")->check(CLI::NonNegativeNumber);
  cmd->callback([=] {
    const demo::ReplayResult r = demo::ReplayDemo(*file, *k);
    std::printf("replay demo_%d: %d steps, max state difference %.3g (tolerance 1e-9), success "
                "%s (stored %s): %s\n",
                *k, r.steps, r.max_state_error, r.replayed_success ? "yes" : "no",
                r.stored_success ? "yes" : "no", r.reproduced() ? "reproduced" : "NOT reproduced");
    if (!r.reproduced()) throw Error("replay did not reproduce the stored demonstration");
  });
}

void RegisterBenchDemo(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("demo", "demonstrations per minute, both views + cues");
  auto task = std::make_shared<std::string>("tasks/pick_place_bowl.json");
  auto episodes = std::make_shared<int>(6);
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--task", *task, "task file");
  cmd->add_option("--episodes", *episodes, "episodes per worker count")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([=] {
    nlohmann::json rows = nlohmann::json::array();
    for (int w : {1, 2}) {
      demo::DemoOptions o;
      o.task = *task;
      o.episodes = *episodes;
      o.workers = w;
      o.progress = false;
      o.out = std::filesystem::temp_directory_path() /
              ("axb_bench_demo_" + std::to_string(getpid()) + ".hdf5");
      const demo::DemoSummary s = demo::GenerateDemos(o);
      std::filesystem::remove(o.out);
      rows.push_back({{"workers", w}, {"demos_per_min", s.demos_per_min()},
                      {"episodes", s.attempted}, {"kept", s.kept}, {"wall_s", s.wall_s}});
    }
    if (*json) {
      std::cout << nlohmann::json{{"benchmark", "demo"},
                                  {"demos_per_min", rows[0]["demos_per_min"]},
                                  {"by_workers", rows},
                                  {"settings", {{"task", *task}, {"views", 2}, {"cues", 2}}}}
                       .dump()
                << "\n";
      return;
    }
    std::printf("demo benchmark (%s, front + wrist RGB + cues, HDF5 with gzip images)\n",
                task->c_str());
    for (const auto& r : rows) {
      std::printf("  workers %d: %6.1f demos/min (%d episodes, %d kept, %.1f s)\n",
                  r["workers"].get<int>(), r["demos_per_min"].get<double>(),
                  r["episodes"].get<int>(), r["kept"].get<int>(), r["wall_s"].get<double>());
    }
  });
}

}  // namespace axisbench::app
