#include "axisbench/rollout/records.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/rollout/episode.hpp"

namespace axisbench::rollout {

namespace fs = std::filesystem;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround(q * (v.size() - 1)))];
}

core::Json StagesRecord(const task::StageList& stages) {
  core::Json j = {{"names", stages.Names()}, {"file", nullptr}, {"fnv1a64", nullptr}};
  if (!stages.source.empty()) {
    std::ifstream in(stages.source, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    j["file"] = core::PortablePath(stages.source);
    j["fnv1a64"] = HashHex(Fnv1a(bytes));
  }
  return j;
}

core::Json EpisodeOutcome(const EpisodeStats& s) {
  double mean = 0;
  for (double l : s.latency_ms) mean += l / static_cast<double>(s.latency_ms.size());
  core::Json out = {{"success", s.success},
          {"success_once", s.success},
          {"success_at_end", s.success_at_end},
          {"steps", s.steps},
          {"success_step", s.success_step},
          {"queries", s.queries},
          {"wall_s", s.wall_s},
          {"latency_ms", {{"mean", mean}, {"p50", Quantile(s.latency_ms, 0.5)},
                          {"p95", Quantile(s.latency_ms, 0.95)}}},
          {"actions_hash", HashHex(s.actions_hash)},
          {"error", s.error.empty() ? core::Json(nullptr) : core::Json(s.error)}};
  if (!s.stages.empty()) {
    core::Json stages = core::Json::array();
    for (const auto& [name, o] : s.stages) {
      stages.push_back(
          {{"name", name},
           {"first_step", o.first_step >= 0 ? core::Json(o.first_step) : core::Json(nullptr)},
           {"at_reset", o.at_reset},
           {"at_end", o.at_end}});
    }
    out["stages"] = std::move(stages);
    out["furthest_stage"] = s.furthest_stage >= 0 ? core::Json(s.stages[s.furthest_stage].name)
                                                  : core::Json(nullptr);
    out["furthest_stage_index"] = s.furthest_stage;
  }
  return out;
}

void AppendEpisode(const fs::path& dir, const core::Json& record) {
  const fs::path path = dir / kEpisodesFile;
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) throw Error(path.string() + ": cannot open for appending");
  const std::string text = record.dump() + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());
  ::fsync(fd);
  ::close(fd);
  if (n != static_cast<ssize_t>(text.size())) throw Error(path.string() + ": write failed");
}

std::vector<core::Json> ReadEpisodes(const fs::path& dir) {
  std::vector<core::Json> out;
  std::ifstream in(dir / kEpisodesFile);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      out.push_back(core::Json::parse(line));
    } catch (const nlohmann::json::parse_error&) {
      // A line cut short by a crash: that episode is simply not finished.
    }
  }
  return out;
}

std::set<int> FinishedEpisodes(const fs::path& dir) {
  std::set<int> done;
  for (const auto& rec : ReadEpisodes(dir)) {
    if (rec["error"].is_null()) done.insert(rec["index"].get<int>());
  }
  return done;
}

std::set<int> PrepareResume(const fs::path& dir) {
  std::set<int> done;
  const fs::path path = dir / kEpisodesFile;
  if (!fs::exists(path)) return done;
  std::vector<std::string> keep;
  for (const auto& rec : ReadEpisodes(dir)) {
    if (!rec["error"].is_null()) continue;
    if (done.insert(rec["index"].get<int>()).second) keep.push_back(rec.dump());
  }
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    for (const auto& l : keep) out << l << "\n";
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
  return done;
}

}  // namespace axisbench::rollout
