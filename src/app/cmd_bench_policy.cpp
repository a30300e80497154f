// `axisbench bench policy`: the harness's own cost per policy query.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/bench/closed_loop.hpp"
#include "axisbench/policy/bench.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterBenchPolicy(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "policy", "cost per query of a two-view observation with cues (zero server by default)");
  auto opts = std::make_shared<policy::PolicyBenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->add_option("--policy", opts->url, "ws://HOST:PORT of a server (default: start the zero server)");
  cmd->add_option("--size", opts->image_size, "image side, pixels")->check(CLI::Range(8, 4096));
  cmd->add_option("--repeats", opts->repeats, "queries timed (the median is reported)")
      ->check(CLI::PositiveNumber);
  auto loop = std::make_shared<bench::ClosedLoopBenchOptions>();
  cmd->add_option("--loop-episodes", loop->episodes, "closed-loop episodes per row")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-steps", loop->max_steps, "control steps per closed-loop episode")
      ->check(CLI::PositiveNumber);
  cmd->callback([opts, json, loop] {
    const policy::PolicyBenchResult r = policy::BenchPolicyQuery(*opts);
    const auto rows = bench::BenchClosedLoop(*loop);
    nlohmann::json loop_json = nlohmann::json::array();
    for (const auto& row : rows) {
      loop_json.push_back({{"policy", row.policy},
                           {"workers", row.workers},
                           {"control_steps_per_s", row.control_steps_per_s},
                           {"control_steps_per_s_per_worker", row.control_steps_per_s_per_worker},
                           {"steps", row.steps},
                           {"wall_s", row.wall_s}});
    }
    const double server_speedup = bench::Speedup(rows, "reference_server", 2);
    const double null_speedup = bench::Speedup(rows, "null_in_process", 2);
    const double client_ms = r.encode_ms + r.reply_decode_ms;
    // llvmpipe's own render threads: unset, one worker already spreads over every core.
    const char* lp_threads = std::getenv("LP_NUM_THREADS");
    if (*json) {
      nlohmann::json j = {{"benchmark", "policy"},
                          {"query_overhead_ms", r.query_overhead_ms},
                          {"client_codec_ms", client_ms},
                          {"encode_ms", r.encode_ms},
                          {"reply_decode_ms", r.reply_decode_ms},
                          {"round_trip_ms", r.round_trip_ms},
                          {"server_infer_ms", r.server_infer_ms},
                          {"server_unpack_ms", r.server_unpack_ms},
                          {"control_steps_per_s", rows.front().control_steps_per_s},
                          {"closed_loop", loop_json},
                          {"speedup_2_workers_reference_server", server_speedup},
                          {"speedup_2_workers_null_policy", null_speedup},
                          {"settings",
                           {{"image_size", opts->image_size},
                            {"views", opts->views},
                            {"cues", opts->cues},
                            {"request_bytes", r.request_bytes},
                            {"repeats", r.repeats},
                            {"loop_episodes", loop->episodes},
                            {"loop_steps", loop->max_steps},
                            {"LP_NUM_THREADS", lp_threads ? lp_threads : "unset"},
                            {"url", r.url}}}};
      std::cout << j.dump() << "\n";
      return;
    }
    std::printf("policy benchmark (%d views %d² + cues, %zu bytes per request, %s, median of %d)\n",
                opts->views, opts->image_size, r.request_bytes, r.url.c_str(), r.repeats);
    std::printf("  query overhead    %8.3f ms  (round trip + codec - server compute)\n"
                "  client codec      %8.3f ms  (encode %.3f + reply decode %.3f)\n"
                "  round trip        %8.3f ms  (server unpack %.3f, infer %.3f)\n",
                r.query_overhead_ms, client_ms, r.encode_ms, r.reply_decode_ms, r.round_trip_ms,
                r.server_unpack_ms, r.server_infer_ms);
    std::printf("closed loop (%s, both views + cues, %d episodes x %d steps a row):\n",
                loop->task.c_str(), loop->episodes, loop->max_steps);
    for (const auto& row : rows) {
      std::printf("  %-17s workers %d: %8.1f control steps/s (%.1f per worker)\n",
                  row.policy.c_str(), row.workers, row.control_steps_per_s,
                  row.control_steps_per_s_per_worker);
    }
    std::printf("  2 workers / 1: reference server %.2fx, null policy (the harness alone) %.2fx\n",
                server_speedup, null_speedup);
  });
}

void RegisterBenchBatch(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "batch", "episodes/min by --batch and worker count against a simulated slow server");
  auto o = std::make_shared<bench::BatchBenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->add_option("--task", o->task, "task file");
  cmd->add_option("--batch", o->batches, "batch sizes, e.g. 1,2,4,8,16")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--workers", o->workers, "worker counts, e.g. 1,2")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--latency-ms", o->latency_ms,
                  "the simulated server's time per request, whatever its batch (0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--checkpoint", o->checkpoint, "also rows against the BC server of this checkpoint");
  cmd->add_option("--episodes", o->episodes, "episodes per row")->check(CLI::PositiveNumber);
  cmd->add_option("--steps", o->max_steps, "control steps per episode")->check(CLI::PositiveNumber);
  cmd->add_flag("!--no-null", o->null_policy, "skip the in-process null policy rows");
  cmd->callback([o, json] {
    const auto rows = bench::BenchBatch(*o);
    const auto base = [&](const bench::BatchBenchRow& row) {
      for (const auto& r : rows) {
        if (r.server == row.server && r.workers == row.workers && r.batch == 1) {
          return r.episodes_per_min;
        }
      }
      return 0.0;
    };
    nlohmann::json out = nlohmann::json::array();
    for (const auto& row : rows) {
      const double b = base(row);
      out.push_back({{"server", row.server}, {"workers", row.workers}, {"batch", row.batch},
                     {"episodes", row.episodes}, {"steps", row.steps}, {"wall_s", row.wall_s},
                     {"episodes_per_min", row.episodes_per_min},
                     {"control_steps_per_s", row.control_steps_per_s},
                     {"speedup_vs_batch_1", b > 0 ? row.episodes_per_min / b : 0.0},
                     {"seconds", {{"advance", row.advance_s}, {"observation", row.observation_s},
                                  {"submit", row.submit_s}, {"collect", row.collect_s},
                                  {"worker_cpu", row.worker_cpu_s},
                                  {"server_cpu", row.server_cpu_s}}}});
    }
    if (*json) {
      std::cout << nlohmann::json({{"benchmark", "batch"},
                                   {"rows", out},
                                   {"settings",
                                    {{"task", o->task}, {"episodes", o->episodes},
                                     {"steps", o->max_steps}, {"latency_ms", o->latency_ms},
                                     {"checkpoint", o->checkpoint}}}})
                       .dump()
                << "\n";
      return;
    }
    std::printf("batch benchmark (%s, %d episodes x %d steps a row, both views + cues)\n",
                o->task.c_str(), o->episodes, o->max_steps);
    std::printf("  %-17s %7s %5s %12s %8s   per control step, ms: %s\n", "server", "workers",
                "batch", "episodes/min", "speedup", "step+render  obs  send  wait  worker CPU  server CPU");
    for (const auto& j : out) {
      const auto& t = j["seconds"];
      const double steps = j["steps"].get<double>();
      const auto ms = [&](const char* key) { return 1e3 * t[key].get<double>() / steps; };
      std::printf("  %-17s %7d %5d %12.1f %7.2fx   %11.2f %5.2f %5.2f %5.2f %11.2f %11.2f\n",
                  j["server"].get<std::string>().c_str(), j["workers"].get<int>(),
                  j["batch"].get<int>(), j["episodes_per_min"].get<double>(),
                  j["speedup_vs_batch_1"].get<double>(), ms("advance"), ms("observation"),
                  ms("submit"), ms("collect"), ms("worker_cpu"),
                  ms("server_cpu"));
    }
  });
}

}  // namespace axisbench::app
