#include "axisbench/score/scorecard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "axisbench/core/error.hpp"
#include "axisbench/rollout/records.hpp"
#include "axisbench/score/funnel.hpp"
#include "axisbench/score/report.hpp"

namespace axisbench::score {

using rollout::ReadEpisodes;

namespace {

namespace fs = std::filesystem;
using core::Json;
using core::JsonPath;

constexpr double kZ95 = 1.959963984540054;  // the two-sided 95% normal quantile
constexpr const char* kNominal = "nominal";
constexpr const char* kMeanOfAxes = "mean_of_axes";
constexpr const char* kCompareFormat = "axisbench.compare/1";
constexpr int kBisectionSteps = 200;  // halvings of [-1, 1]: far below double resolution

// k successes of n recorded episodes, errors among them.
struct Tally {
  int k = 0, n = 0, errors = 0;
};

// {k, n, rate, wilson95, errors}.
Json ScoreJson(const Tally& t) {
  const auto [lo, hi] = Wilson95(t.k, t.n);
  return {{"k", t.k}, {"n", t.n}, {"rate", t.n ? double(t.k) / t.n : 0.0},
          {"wilson95", {lo, hi}}, {"errors", t.errors}};
}

// ScoreJson with the manifest's count and the note a zero rate or an empty tally gets.
Json ScoreJson(const Tally& t, int expected, const char* what) {
  Json j = ScoreJson(t);
  j["expected"] = expected;
  if (t.n > 0 && t.k == 0) {
    j["note"] = std::string("no success: no evidence about this ") + what + " for this policy";
  } else if (t.n == 0) {
    j["note"] = std::string("no episode of this ") + what + " recorded";
  }
  return j;
}

std::string Join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

bool IsSha256(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// `text` to `path` under a temporary name, then renamed into place.
void WriteText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

// What the headline formula says, in words.
std::string HeadlineDescription(const std::vector<std::string>& axes) {
  return "the mean of the success rates of the axes " + Join(axes, ", ") +
         ", each axis weighted equally whatever its number of episodes";
}

// The score test statistic of Tango (1998) for the paired difference `delta` = p12 - p21,
// x = n12 and y = n21 the discordant counts of n pairs: (x - y - n delta) / sqrt(n (2 q +
// delta (1 - delta))), q the maximum-likelihood p21 under that delta (a quadratic's root).
double TangoScore(int x, int y, int n, double delta) {
  const double a = 2.0 * n;
  const double b = -x - y + (2.0 * n - x + y) * delta;
  const double c = -y * delta * (1 - delta);
  const double q = std::max(0.0, (std::sqrt(std::max(0.0, b * b - 4 * a * c)) - b) / (2 * a));
  const double numerator = x - y - n * delta;
  const double variance = n * (2 * q + delta * (1 - delta));
  if (variance <= 0) return numerator == 0 ? 0.0 : std::copysign(HUGE_VAL, numerator);
  return numerator / std::sqrt(variance);
}

// The delta in [lo, hi] where the (decreasing) score falls through `target`.
double SolveTango(int x, int y, int n, double target, double lo, double hi) {
  for (int i = 0; i < kBisectionSteps; ++i) {
    const double mid = 0.5 * (lo + hi);
    (TangoScore(x, y, n, mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Paired tallies of two cards over a set of ids.
struct Paired {
  int n = 0, a_k = 0, b_k = 0, a_only = 0, b_only = 0;
  void Add(bool a, bool b) {
    ++n;
    a_k += a;
    b_k += b;
    a_only += a && !b;
    b_only += b && !a;
  }
  Json ToJson() const {
    if (n == 0) {
      return {{"n", 0}, {"a_rate", nullptr}, {"b_rate", nullptr}, {"difference", nullptr},
              {"tango95", {-1.0, 1.0}}, {"a_only", 0}, {"b_only", 0}, {"mcnemar_p", 1.0},
              {"note", "no paired episode"}};
    }
    const auto [lo, hi] = TangoPairedDifference95(b_only, a_only, n);
    return {{"n", n}, {"a_rate", double(a_k) / n}, {"b_rate", double(b_k) / n},
            {"difference", double(b_only - a_only) / n}, {"tango95", {lo, hi}},
            {"a_only", a_only}, {"b_only", b_only}, {"mcnemar_p", McNemarExactP(a_only, b_only)}};
  }
};

std::string SuiteText(const Json& card) {
  const Json& s = card["suite"];
  return s["name"].get<std::string>() + " (sha256 " + s["sha256"].get<std::string>() + ")";
}

}  // namespace

std::vector<std::string> ScorecardAxes(const Json& card) {
  std::vector<std::string> order;
  for (const auto& a : card["aggregation"]["axes"]) order.push_back(a.get<std::string>());
  for (const auto& [axis, _] : card["axes"].items()) {
    if (std::find(order.begin(), order.end(), axis) == order.end()) order.push_back(axis);
  }
  return order;
}

std::pair<double, double> NewcombeDifference95(int k1, int n1, int k2, int n2) {
  AXB_CHECK(n1 > 0 && n2 > 0 && k1 >= 0 && k1 <= n1 && k2 >= 0 && k2 <= n2,
            "NewcombeDifference95: counts out of range");
  const double p1 = double(k1) / n1, p2 = double(k2) / n2;
  const auto [l1, u1] = Wilson95(k1, n1);
  const auto [l2, u2] = Wilson95(k2, n2);
  const double d = p1 - p2;
  return {d - std::hypot(p1 - l1, u2 - p2), d + std::hypot(u1 - p1, p2 - l2)};
}

std::pair<double, double> TangoPairedDifference95(int only_first, int only_second, int n) {
  AXB_CHECK(only_first >= 0 && only_second >= 0 && only_first + only_second <= n,
            "TangoPairedDifference95: counts out of range");
  if (n == 0) return {-1.0, 1.0};
  const double estimate = double(only_first - only_second) / n;
  const double lo = only_second == n ? -1.0
                                     : SolveTango(only_first, only_second, n, kZ95, -1.0, estimate);
  const double hi = only_first == n ? 1.0
                                    : SolveTango(only_first, only_second, n, -kZ95, estimate, 1.0);
  return {lo, hi};
}

double McNemarExactP(int b, int c) {
  AXB_CHECK(b >= 0 && c >= 0, "McNemarExactP: negative count");
  const int total = b + c;
  if (total == 0) return 1.0;
  double tail = 0.0;  // P[X <= min(b, c)], summed in log space so large totals do not underflow
  for (int i = 0; i <= std::min(b, c); ++i) {
    tail += std::exp(std::lgamma(total + 1.0) - std::lgamma(i + 1.0) - std::lgamma(total - i + 1.0) -
                     total * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

Json BuildScorecard(const Json& suite_run, const std::vector<Json>& episodes,
                    const std::optional<std::string>& label, const std::string& source) {
  const JsonPath run(suite_run, source);
  if (!suite_run.is_object()) run.Fail("expected an object (a suite run's suite_run.json)");
  const JsonPath suite = run["suite"];
  const std::string sha = suite["sha256"].String();
  if (!IsSha256(sha)) suite["sha256"].Fail("expected 64 lowercase hex digits, got \"" + sha + "\"");

  // The manifest's episodes per axis and task.
  std::map<std::string, std::map<std::string, int>> expected;
  int total = 0;
  const JsonPath counts = run["counts"];
  if (!counts.value().is_object() || counts.value().empty()) counts.Fail("expected a non-empty object");
  for (const auto& [axis, tasks] : counts.value().items()) {
    const JsonPath a = counts[axis];
    if (!tasks.is_object() || tasks.empty()) a.Fail("expected a non-empty object of task counts");
    for (const auto& [task, _] : tasks.items()) {
      const int m = a[task].Int();
      if (m < 1) a[task].Fail("expected a positive episode count, got " + std::to_string(m));
      expected[axis][task] = m;
      total += m;
    }
  }

  const JsonPath aggregation = run["aggregation"];
  const std::string formula = aggregation["headline"].String();
  if (formula != kMeanOfAxes) {
    aggregation["headline"].Fail("unknown aggregation formula \"" + formula + "\" (known: " +
                                 kMeanOfAxes + ")");
  }
  std::vector<std::string> headline_axes;
  const JsonPath listed = aggregation["axes"];
  for (size_t i = 0; i < listed.size(); ++i) {
    const std::string axis = listed[i].String();
    if (!expected.count(axis)) listed[i].Fail("axis \"" + axis + "\" is not in counts");
    headline_axes.push_back(axis);
  }
  if (headline_axes.empty()) listed.Fail("expected at least one axis");
  const double underpowered_halfwidth = aggregation["underpowered_halfwidth"].Number(0.0, 1.0);

  const bool official = run["official"].Bool();
  std::vector<std::string> reasons;
  if (run.Has("unofficial_reasons")) {
    const JsonPath r = run["unofficial_reasons"];
    for (size_t i = 0; i < r.size(); ++i) reasons.push_back(r[i].String());
  }

  // One record per id: the last error-free one, else the last one.
  const std::string episodes_source = source + " (its episodes.jsonl)";
  std::map<std::string, size_t> chosen;
  for (size_t i = 0; i < episodes.size(); ++i) {
    const JsonPath e(episodes[i], episodes_source, "record " + std::to_string(i + 1));
    if (!episodes[i].is_object()) e.Fail("expected an object");
    const std::string id = e["id"].String(), axis = e["axis"].String(), task = e["task"].String();
    if (!expected.count(axis) || !expected[axis].count(task)) {
      e.Fail("episode \"" + id + "\": axis \"" + axis + "\", task \"" + task +
             "\" is not in the suite run's counts");
    }
    const bool error = episodes[i].contains("error") && !episodes[i]["error"].is_null();
    if (!error) e["success"].Bool();  // an error-free record must say how it ended
    const auto it = chosen.find(id);
    if (it == chosen.end()) {
      chosen.emplace(id, i);
      continue;
    }
    const Json& kept = episodes[it->second];
    if (kept["axis"] != episodes[i]["axis"] || kept["task"] != episodes[i]["task"]) {
      e.Fail("episode \"" + id + "\" was recorded before under another axis or task");
    }
    if (!error || !kept["error"].is_null()) it->second = i;
  }

  std::map<std::string, Tally> axis_tally;
  std::map<std::string, std::map<std::string, Tally>> task_tally;
  // Stages (records without them, from before stages existed, leave these empty).
  std::map<std::string, std::map<std::string, Funnel>> task_funnel;
  std::map<std::string, std::pair<double, int>> axis_progress;  // sum, episodes
  Json stage_outcomes = Json::object();
  Json outcomes = Json::object();
  std::map<std::string, std::vector<std::string>> ids;
  for (const auto& [id, i] : chosen) {
    const Json& e = episodes[i];
    const std::string axis = e["axis"].get<std::string>(), task = e["task"].get<std::string>();
    const bool error = e.contains("error") && !e["error"].is_null();
    const bool success = !error && e["success"].get<bool>();
    for (Tally* t : {&axis_tally[axis], &task_tally[axis][task]}) {
      ++t->n;
      t->k += success;
      t->errors += error;
    }
    if (task_tally[axis][task].n > expected[axis][task]) {
      throw InputError(episodes_source + ": more distinct episode ids of " + axis + "/" + task +
                       " than the " + std::to_string(expected[axis][task]) +
                       " the suite run's counts give");
    }
    outcomes[id] = success;
    ids[axis].push_back(id);  // in id order: `chosen` is sorted
    if (e.contains("stages")) {
      task_funnel[axis][task].Add(e);  // error-free records only
      Json reached = Json::array();
      for (const auto& st : e["stages"]) reached.push_back(!error && !st["first_step"].is_null());
      stage_outcomes[id] = {{"task", task}, {"reached", reached}};
      // An error reaches nothing, as it succeeds in nothing.
      auto& [sum, n] = axis_progress[axis];
      sum += error ? 0.0
                   : (e.value("furthest_stage_index", -1) + 1.0) / static_cast<double>(e["stages"].size());
      ++n;
    }
  }
  const int done = static_cast<int>(chosen.size());
  const bool complete = done == total;

  Json axes = Json::object();
  for (const auto& [axis, tasks] : expected) {
    int axis_expected = 0;
    Json task_json = Json::object();
    for (const auto& [task, m] : tasks) {
      axis_expected += m;
      task_json[task] = ScoreJson(task_tally[axis][task], m, "task");
      const Funnel& f = task_funnel[axis][task];
      if (!f.empty()) task_json[task]["funnel"] = f.ToJson();
    }
    Json a = ScoreJson(axis_tally[axis], axis_expected, "axis");
    a["tasks"] = task_json;
    if (const auto it = axis_progress.find(axis); it != axis_progress.end()) {
      a["mean_progress"] = it->second.first / it->second.second;
    }
    axes[axis] = a;
  }
  const bool has_nominal = expected.count(kNominal) > 0;
  if (has_nominal) {
    for (const auto& [axis, tasks] : expected) {
      if (axis == kNominal) continue;
      // Nominal on this axis's own tasks: an axis that runs a few of the suite's tasks is
      // compared with those tasks unperturbed, not with every task's nominal episodes.
      Tally nom;
      Json nominal_tasks = Json::array();
      for (const auto& [task, _] : tasks) {
        if (!expected[kNominal].count(task)) continue;
        const Tally& n = task_tally[kNominal][task];
        nom.k += n.k;
        nom.n += n.n;
        nom.errors += n.errors;
        nominal_tasks.push_back(task);
      }
      const Tally& t = axis_tally[axis];
      Json drop;
      if (nom.n == 0 || t.n == 0) {
        drop = {{"drop", nullptr}, {"newcombe95", nullptr}, {"underpowered", true},
                {"note", "no episode recorded on this axis or the nominal one"}};
      } else {
        const auto [lo, hi] = NewcombeDifference95(nom.k, nom.n, t.k, t.n);
        drop = {{"drop", double(nom.k) / nom.n - double(t.k) / t.n},
                {"newcombe95", {lo, hi}},
                {"underpowered", lo <= 0.0 && hi >= 0.0 && (hi - lo) / 2 > underpowered_halfwidth}};
        if (nom.k == 0) drop["note"] = "no nominal success: a drop cannot show";
      }
      drop["nominal"] = ScoreJson(nom);
      drop["nominal_tasks"] = nominal_tasks;
      axes[axis]["drop_from_nominal"] = drop;
    }
  }

  Json headline_rate = 0.0;
  for (const auto& axis : headline_axes) {
    const Tally& t = axis_tally[axis];
    if (t.n == 0) {
      headline_rate = nullptr;
      break;
    }
    headline_rate = headline_rate.get<double>() + double(t.k) / t.n / headline_axes.size();
  }

  // Progress, as the headline: the mean over the headline's axes of each axis's mean progress.
  Json progress = headline_axes.empty() ? Json(nullptr) : Json(0.0);
  for (const auto& axis : headline_axes) {
    const auto it = axis_progress.find(axis);
    if (it == axis_progress.end()) {
      progress = nullptr;
      break;
    }
    progress = progress.get<double>() + it->second.first / it->second.second / headline_axes.size();
  }

  std::vector<std::string> not_ranked;
  if (!complete) {
    not_ranked.push_back("incomplete: " + std::to_string(done) + " of " + std::to_string(total) +
                         " episodes");
  }
  if (!official) {
    not_ranked.push_back("unofficial: " + (reasons.empty() ? std::string("no reason recorded")
                                                           : Join(reasons, "; ")));
  }
  std::string name;
  if (label) {
    name = *label;
  } else if (run.Has("label")) {
    name = run["label"].String();
  } else if (suite_run.contains("policy") && suite_run["policy"].is_object() &&
             suite_run["policy"].contains("url") && suite_run["policy"]["url"].is_string()) {
    name = suite_run["policy"]["url"].get<std::string>();
  } else {
    name = "unnamed policy";
  }

  Json ids_json = Json::object();
  for (const auto& [axis, list] : ids) ids_json[axis] = list;
  return {
      {"format", kScorecardFormat},
      {"suite", {{"name", suite["name"].String()}, {"sha256", sha},
                 {"file", suite.StringOr("file", "")}}},
      {"label", name},
      {"policy", suite_run.value("policy", Json(nullptr))},
      {"provenance", suite_run.value("provenance", Json(nullptr))},
      {"constants", suite_run.value("constants", Json(nullptr))},
      {"official", official},
      {"unofficial_reasons", reasons},
      {"complete", complete},
      {"episodes", {{"done", done}, {"total", total}}},
      {"ranked", complete && official},
      {"not_ranked_because", not_ranked},
      {"aggregation", suite_run["aggregation"]},
      {"headline", {{"formula", formula}, {"description", HeadlineDescription(headline_axes)},
                    {"axes", headline_axes}, {"rate", headline_rate}}},
      {"axes", axes},
      {"nominal", has_nominal ? ScoreJson(axis_tally[kNominal]) : Json(nullptr)},
      {"progress", progress},
      {"outcomes", outcomes},
      {"stage_outcomes", stage_outcomes},
      {"episode_ids", ids_json},
  };
}

Json WriteScorecard(const std::vector<fs::path>& dirs, const std::optional<std::string>& label,
                    const fs::path& out) {
  Json run;
  std::vector<Json> episodes;
  for (const fs::path& dir : dirs) {
    if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such run directory");
    const fs::path run_file = dir / "suite_run.json";
    if (!fs::exists(run_file)) {
      throw InputError(dir.string() + ": no suite_run.json, so not a suite run directory " +
                       "(axisbench suite run writes one)");
    }
    const Json this_run = core::ReadJsonFile(run_file);
    if (run.is_null()) {
      run = this_run;
    } else {  // another shard of the same suite: pooled, official only if every shard is
      if (this_run.value("suite", Json::object()).value("sha256", "") !=
          run["suite"].value("sha256", "")) {
        throw InputError(run_file.string() + ": a run of another suite than " +
                         (dirs.front() / "suite_run.json").string() + "'s (sha256 differs)");
      }
      run["official"] = run.value("official", false) && this_run.value("official", false);
      for (const auto& r : this_run.value("unofficial_reasons", Json::array())) {
        run["unofficial_reasons"].push_back(r);
      }
    }
    for (auto& e : ReadEpisodes(dir)) episodes.push_back(std::move(e));
  }
  const fs::path dir = out.empty() ? dirs.front() : out;
  const Json card = BuildScorecard(run, episodes, label, (dirs.front() / "suite_run.json").string());
  fs::create_directories(dir);
  core::WriteJsonFile(dir / "scorecard.json", card);
  WriteScorecardPage(card, dir / "scorecard.html");
  return card;
}

Json ReadScorecard(const fs::path& path) {
  fs::path file = path;
  if (fs::is_directory(path)) {
    file = path / "scorecard.json";
    if (!fs::exists(file)) {
      throw InputError(path.string() + ": no scorecard.json in this directory (score the run " +
                       "first: axisbench suite score " + path.string() + ")");
    }
  } else if (!fs::exists(path)) {
    throw InputError(path.string() + ": no such scorecard file or run directory");
  }
  const Json card = core::ReadJsonFile(file);
  const JsonPath c(card, file.string());
  if (!card.is_object() || card.value("format", Json()) != kScorecardFormat) {
    c.Fail(std::string("not an axisbench scorecard (expected \"format\": \"") + kScorecardFormat +
           "\")");
  }
  c["suite"]["name"].String();
  c["suite"]["sha256"].String();
  c["label"].String();
  c["ranked"].Bool();
  for (const char* key : {"outcomes", "episode_ids", "axes", "headline", "aggregation"}) {
    if (!c[key].value().is_object()) c[key].Fail("expected an object");
  }
  c["aggregation"]["axes"].size();
  for (const auto& [id, success] : card["outcomes"].items()) c["outcomes"][id].Bool();
  return card;
}

void RequireSameSuite(const std::vector<const Json*>& cards) {
  for (const Json* card : cards) {
    if ((*card)["suite"]["sha256"] != (*cards.front())["suite"]["sha256"]) {
      throw InputError("scorecards of different suites: " + SuiteText(*cards.front()) + " vs " +
                       SuiteText(*card));
    }
  }
}

Json CompareScorecards(const Json& a, const Json& b) {
  RequireSameSuite({&a, &b});
  const Json& a_out = a["outcomes"];
  const Json& b_out = b["outcomes"];
  Paired overall;
  int only_a = 0;
  for (const auto& [id, success] : a_out.items()) {
    if (b_out.contains(id)) {
      overall.Add(success.get<bool>(), b_out[id].get<bool>());
    } else {
      ++only_a;
    }
  }
  const int only_b = static_cast<int>(b_out.size()) - overall.n;
  Json axes = Json::object();
  std::map<std::string, Paired> per_axis;
  for (const auto& axis : ScorecardAxes(a)) {
    Paired& p = per_axis[axis];
    for (const auto& id : a["episode_ids"].value(axis, Json::array())) {
      const std::string key = id.get<std::string>();
      if (b_out.contains(key)) p.Add(a_out[key].get<bool>(), b_out[key].get<bool>());
    }
    axes[axis] = p.ToJson();
  }
  // The headline formula (mean_of_axes) over the paired episodes.
  Json headline = {{"a", 0.0}, {"b", 0.0}, {"difference", 0.0}};
  const Json& listed = a["aggregation"]["axes"];
  for (const auto& axis_json : listed) {
    const Paired& p = per_axis[axis_json.get<std::string>()];
    if (p.n == 0) {
      headline = {{"a", nullptr}, {"b", nullptr}, {"difference", nullptr}};
      break;
    }
    headline["a"] = headline["a"].get<double>() + double(p.a_k) / p.n / listed.size();
    headline["b"] = headline["b"].get<double>() + double(p.b_k) / p.n / listed.size();
  }
  if (!headline["a"].is_null()) {
    headline["difference"] = headline["b"].get<double>() - headline["a"].get<double>();
  }
  // Per task and stage, paired on the ids both cards recorded stages for.
  Json stages = Json::object();
  const Json& a_st = a.value("stage_outcomes", Json::object());
  const Json& b_st = b.value("stage_outcomes", Json::object());
  std::map<std::string, std::vector<Paired>> per_stage;
  std::map<std::string, std::vector<std::string>> stage_names;
  for (const auto& [id, sa] : a_st.items()) {
    if (!b_st.contains(id)) continue;
    const Json& sb = b_st[id];
    const std::string task = sa["task"].get<std::string>();
    if (sb["task"] != sa["task"] || sb["reached"].size() != sa["reached"].size()) continue;
    auto& pairs = per_stage[task];
    pairs.resize(sa["reached"].size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      pairs[k].Add(sa["reached"][k].get<bool>(), sb["reached"][k].get<bool>());
    }
  }
  for (const auto& [task, pairs] : per_stage) {
    // The stage names, from A's card (its per-task funnel of any axis).
    std::vector<std::string> names;
    for (const auto& [axis, aj] : a["axes"].items()) {
      if (!names.empty() || !aj["tasks"].contains(task) || !aj["tasks"][task].contains("funnel")) {
        continue;
      }
      for (const auto& st : aj["tasks"][task]["funnel"]["stages"]) names.push_back(st["name"]);
    }
    Json list = Json::array();
    for (size_t k = 0; k < pairs.size(); ++k) {
      Json j = pairs[k].ToJson();
      j["stage"] = k < names.size() ? Json(names[k]) : Json(static_cast<int>(k));
      list.push_back(std::move(j));
    }
    stages[task] = std::move(list);
  }
  auto side = [](const Json& card) {
    return Json{{"label", card["label"]}, {"ranked", card["ranked"]},
                {"not_ranked_because", card.value("not_ranked_because", Json::array())}};
  };
  return {
      {"format", kCompareFormat},
      {"suite", {{"name", a["suite"]["name"]}, {"sha256", a["suite"]["sha256"]}}},
      {"a", side(a)},
      {"b", side(b)},
      {"paired", overall.n},
      {"only_a", only_a},
      {"only_b", only_b},
      {"interval_method",
       "difference b - a with Tango's asymptotic score interval for paired proportions "
       "(Tango 1998), 95%"},
      {"test_method",
       "McNemar's exact test, two-sided: min(1, 2 P[X <= min(a_only, b_only)]), "
       "X ~ Binomial(a_only + b_only, 1/2)"},
      {"overall", overall.ToJson()},
      {"axes", axes},
      {"axis_order", ScorecardAxes(a)},
      {"headline", headline},
      {"stages", stages},
  };
}

Json WriteScorecardComparison(const fs::path& a, const fs::path& b, const fs::path& out) {
  const Json comparison = CompareScorecards(ReadScorecard(a), ReadScorecard(b));
  const std::string md = ComparisonMarkdown(comparison);
  fs::create_directories(out);
  core::WriteJsonFile(out / "compare.json", comparison);
  WriteText(out / "compare.md", md);
  return comparison;
}

void WriteLeaderboard(const std::vector<fs::path>& scorecards, const fs::path& out) {
  if (scorecards.empty()) throw InputError("leaderboard: no scorecard given");
  std::vector<Json> cards;
  for (const auto& path : scorecards) cards.push_back(ReadScorecard(path));
  const std::string md = LeaderboardMarkdown(cards);
  fs::create_directories(out);
  WriteText(out / "leaderboard.md", md);
  WriteLeaderboardPage(cards, md, out / "leaderboard.html");
}

}  // namespace axisbench::score
