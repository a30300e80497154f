#pragma once
// A run directory's episode records: DIR/episodes.jsonl, one JSON line per finished episode
// (which episode it was, then its outcome), appended as episodes end and read back by resumes,
// reports and scorecards.

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::rollout {

struct EpisodeStats;

inline constexpr const char* kEpisodesFile = "episodes.jsonl";

// The q-quantile (0..1) of `values` by nearest rank; 0 for none.
double Quantile(std::vector<double> values, double q);

// An episode record's outcome keys: success, steps, success_step, queries, wall_s, latency_ms,
// actions_hash, error.
core::Json EpisodeOutcome(const EpisodeStats& stats);

// Appends `record` as one line of DIR/episodes.jsonl with a single write(2) on an O_APPEND
// descriptor (flushed), so the lines of several worker processes never interleave.
void AppendEpisode(const std::filesystem::path& dir, const core::Json& record);

// The finished-episode records of a run directory (a truncated last line is ignored).
std::vector<core::Json> ReadEpisodes(const std::filesystem::path& dir);

// The indices a previous run in `dir` finished without an error (read only).
std::set<int> FinishedEpisodes(const std::filesystem::path& dir);
// Keeps the finished (error-free) records of a previous run, one per index, and rewrites the
// file atomically without the others (errors, duplicates, a truncated last line); returns
// their indices. Call with the RunLock held.
std::set<int> PrepareResume(const std::filesystem::path& dir);

}  // namespace axisbench::rollout
