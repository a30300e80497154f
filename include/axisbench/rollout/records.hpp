#pragma once
// A run directory's episode records: DIR/episodes.jsonl, one JSON line per finished episode
// (which episode it was, then its outcome), appended as episodes end and read back by resumes,
// reports and scorecards.

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/task/stages.hpp"

namespace axisbench::rollout {

struct EpisodeStats;

inline constexpr const char* kEpisodesFile = "episodes.jsonl";

// The q-quantile (0..1) of `values` by nearest rank; 0 for none.
double Quantile(std::vector<double> values, double q);

// An episode record's outcome keys: success (= success_once: the task's success predicate held
// for its hold_steps at some step), success_at_end (it held after the last step), steps,
// success_step, queries, wall_s, latency_ms, actions_hash, error; with stages, `stages` (one
// {name, first_step, at_reset, at_end} per stage, in order), furthest_stage (a name or null) and
// furthest_stage_index (-1 for none).
core::Json EpisodeOutcome(const EpisodeStats& stats);

// What a run records of its stage list: {"names": [...], "file": the stage file relative to the
// resource root (null without one), "fnv1a64": the hash of its bytes (null without one)}.
core::Json StagesRecord(const task::StageList& stages);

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
