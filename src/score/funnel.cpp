#include "axisbench/score/funnel.hpp"

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/score/report.hpp"

namespace axisbench::score {

void Funnel::Add(const core::Json& e) {
  if (!e.value("error", core::Json(nullptr)).is_null() || !e.contains("stages")) return;
  const core::Json& stages = e["stages"];
  std::vector<std::string> names;
  for (const auto& s : stages) names.push_back(s.at("name").get<std::string>());
  if (n_ == 0 && names_.empty()) {
    names_ = names;
    reached_.assign(names.size(), 0);
    after_.assign(names.size(), 0);
  } else if (names != names_) {
    std::string a, b;
    for (const auto& x : names) a += (a.empty() ? "" : ", ") + x;
    for (const auto& x : names_) b += (b.empty() ? "" : ", ") + x;
    throw InputError("episode " + e.value("index", core::Json(-1)).dump() + ": stages (" + a +
                     ") differ from the other episodes' (" + b + ")");
  }
  ++n_;
  bool previous = true;
  for (size_t k = 0; k < names.size(); ++k) {
    const bool hit = !stages[k].at("first_step").is_null();
    reached_[k] += hit;
    after_[k] += hit && previous;
    previous = hit;
  }
  const int furthest = e.value("furthest_stage_index", -1);
  progress_sum_ += static_cast<double>(furthest + 1) / static_cast<double>(names.size());
}

double Funnel::mean_progress() const { return n_ ? progress_sum_ / n_ : 0.0; }

core::Json Funnel::ToJson() const {
  core::Json stages = core::Json::array();
  for (size_t k = 0; k < names_.size(); ++k) {
    stages.push_back({{"name", names_[k]},
                      {"reached", RateJson(reached_[k], n_)},
                      {"given_previous", RateJson(after_[k], previous(k))}});
  }
  return {{"episodes", n_}, {"mean_progress", mean_progress()}, {"stages", stages}};
}

Funnel FunnelOf(const std::vector<core::Json>& episodes) {
  Funnel f;
  for (const auto& e : episodes) f.Add(e);
  return f;
}

}  // namespace axisbench::score
