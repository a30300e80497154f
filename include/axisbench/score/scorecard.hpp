#pragma once
// Scoring a frozen suite's run (`axisbench suite score`), pairing two scorecards (`suite
// compare`) and ranking many (`leaderboard`).
//
// A suite run directory holds suite_run.json (the suite's name and sha256, the manifest's
// episode counts per axis and task, whether the run is official, the policy, provenance,
// constants and the aggregation formula) and episodes.jsonl (one record per finished episode:
// id, axis, task, success, error). An id recorded twice keeps its last error-free record (or
// its last record when every one ended in an error); an episode that ended in an error counts
// as a failure and is also counted among the errors.
//
// scorecard.json ("format": "axisbench.scorecard/1"):
//   suite {name, sha256, file}, label, policy, provenance, constants (copied from the run),
//   official, unofficial_reasons [..], complete, episodes {done, total}, ranked (complete and
//   official), not_ranked_because [..] (empty when ranked),
//   aggregation (the run's block, copied),
//   headline {formula, description, axes [..], rate (null when a listed axis has no episode)},
//   axes {AXIS: {k, n, rate, wilson95 [lo, hi], errors, expected, note?,
//                tasks {TASK: {k, n, rate, wilson95, errors, expected, note?}},
//                drop_from_nominal? (non-nominal axes, when the run has a nominal axis):
//                  {drop, newcombe95 [lo, hi], underpowered, note?}}},
//   nominal (the nominal axis's {k, n, rate, wilson95, errors}, or null),
//   outcomes {id: success} (every recorded episode, errors as false),
//   episode_ids {AXIS: [id, ..]} (sorted; lets a comparison pair per axis).
// k: successes, n: episodes recorded (errors included), expected: episodes in the manifest,
// rate: k / n (0 for n = 0), wilson95: Wilson95(k, n). "note" marks a zero rate with n > 0 (no
// success: no evidence about that axis or task for this policy) and an axis without episodes.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::score {

inline constexpr const char* kScorecardFormat = "axisbench.scorecard/1";

// The 95% interval of p1 - p2 for two independent proportions k1/n1 and k2/n2: Newcombe's
// hybrid score interval ("method 10", Newcombe 1998, Stat Med 17:873), the square-and-add of
// the two Wilson95 intervals. Throws InternalError unless n1 and n2 are positive.
std::pair<double, double> NewcombeDifference95(int k1, int n1, int k2, int n2);

// The 95% interval of p_first - p_second = (only_first - only_second) / n for one set of n
// paired binary outcomes (only_first: pairs where only the first succeeded): Tango's asymptotic
// score interval (Tango 1998, Stat Med 17:891), the difference values that its score test does
// not reject at z = 1.96, each limit found by bisection. [-1, 1] for n = 0. Throws
// InternalError for counts that do not fit n.
std::pair<double, double> TangoPairedDifference95(int only_first, int only_second, int n);

// McNemar's exact two-sided p-value for b and c discordant pairs: min(1, 2 P[X <= min(b, c)])
// with X ~ Binomial(b + c, 1/2); 1 when b + c = 0.
double McNemarExactP(int b, int c);

// The scorecard (schema above) of a run: `suite_run` its suite_run.json (`source` names the
// file in messages), `episodes` its records in file order. `label` overrides suite_run's
// label; without either, the policy's url names it. Throws InputError naming the file and key
// for a malformed suite_run.json, an unknown aggregation formula, an aggregated axis the
// manifest lacks, a record without id/axis/task, or of an axis or task the manifest does not
// count, or more distinct ids of a task than the manifest has.
core::Json BuildScorecard(const core::Json& suite_run, const std::vector<core::Json>& episodes,
                          const std::optional<std::string>& label, const std::string& source);

// Scores the run directories `dirs` (one run, or the shards of one): reads each DIR's
// suite_run.json and episodes.jsonl (a missing one: no episode done), pools them, writes
// scorecard.json and scorecard.html into `out` (default: the first), returns the card. Throws InputError
// (before writing anything) when a DIR or its suite_run.json is missing or bad, or the dirs
// hold runs of different suites.
core::Json WriteScorecard(const std::vector<std::filesystem::path>& dirs,
                          const std::optional<std::string>& label,
                          const std::filesystem::path& out = {});

// The card's axes in the order pages show them: the aggregated axes in the formula's order,
// then the others by name.
std::vector<std::string> ScorecardAxes(const core::Json& card);

// scorecard.html of `card`: the suite and its hash, an official/unofficial banner with the
// reasons (and the incomplete note, "N of M episodes"), the headline with its formula, a bar
// chart of the axes, a table per axis with each task's k/n, rate and Wilson interval, the drops
// from nominal with their Newcombe intervals, provenance and constants. Throws Error if the
// page cannot be written.
void WriteScorecardPage(const core::Json& card, const std::filesystem::path& html);

// A scorecard.json, or the one in a run directory. Throws InputError naming the path when it
// is missing, is not JSON, or is not an axisbench scorecard.
core::Json ReadScorecard(const std::filesystem::path& path);

// Throws InputError "... different suites: NAME (sha256 X) vs NAME (sha256 Y)" unless every
// card has the same suite sha256.
void RequireSameSuite(const std::vector<const core::Json*>& cards);

// compare.json of scorecards A and B, paired on the episode ids both recorded:
//   format "axisbench.compare/1", suite {name, sha256}, a {label, ranked, not_ranked_because},
//   b {...}, paired (ids in both), only_a, only_b (ids in one only),
//   interval_method, test_method (what the intervals and p-values are),
//   axis_order [..] (ScorecardAxes of A), overall and axes {AXIS: ...}, each {n, a_rate, b_rate, difference (b - a),
//     tango95 [lo, hi] (TangoPairedDifference95), a_only (b: A succeeded, B failed),
//     b_only (c: the reverse), mcnemar_p (McNemarExactP(b, c))},
//   headline {a, b, difference}: the aggregation formula over the paired episodes (no
//     interval), null when an aggregated axis has no paired episode.
// Throws InputError when the suites differ (RequireSameSuite).
core::Json CompareScorecards(const core::Json& a, const core::Json& b);

// The comparison as Markdown: a header naming the suite, both labels and the methods, and a
// table with one row per axis and one overall.
std::string ComparisonMarkdown(const core::Json& comparison);

// Reads A and B (ReadScorecard), writes out/compare.json and out/compare.md (creating out),
// returns the comparison. Throws InputError, writing nothing, for bad input.
core::Json WriteScorecardComparison(const std::filesystem::path& a, const std::filesystem::path& b,
                                    const std::filesystem::path& out);

// leaderboard.md of cards of one suite: one row per card, a column "rate % [lo, hi]" per axis
// (the aggregated axes first, in the formula's order), the headline; ranked cards first by
// headline (highest first), then the others marked "not ranked" with their reasons.
// Throws InputError when the suites differ.
std::string LeaderboardMarkdown(const std::vector<core::Json>& cards);

// leaderboard.html: `markdown` (LeaderboardMarkdown of `cards`) as a page, with a bar chart of
// the headlines.
void WriteLeaderboardPage(const std::vector<core::Json>& cards, const std::string& markdown,
                          const std::filesystem::path& html);

// Reads each scorecard (ReadScorecard), writes out/leaderboard.md and out/leaderboard.html
// (creating out). Throws InputError, writing nothing, for bad input.
void WriteLeaderboard(const std::vector<std::filesystem::path>& scorecards,
                      const std::filesystem::path& out);

}  // namespace axisbench::score
