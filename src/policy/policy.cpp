#include "axisbench/policy/policy.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "axisbench/core/error.hpp"

namespace axisbench::policy {

ActionChunk ParseActionChunk(Map reply, std::string_view context) {
  const std::string where = std::string(context) + ": actions: ";
  auto it = reply.find("actions");
  if (it == reply.end()) {
    std::string keys;
    for (const auto& [key, value] : reply) keys += (keys.empty() ? "" : ", ") + key;
    throw InputError(std::string(context) + ": no \"actions\" in the reply (keys: " +
                     (keys.empty() ? "none" : keys) + ")");
  }
  if (!it->second.is_ndarray()) {
    throw InputError(where + "expected an ndarray, got " + it->second.Describe());
  }
  const NdArray& a = it->second.AsNdArray();
  if (a.dtype != "<f4" && a.dtype != "<f8") {
    throw InputError(where + "expected dtype <f4 or <f8, got " + a.dtype);
  }
  const bool single = a.shape.size() == 1 && a.shape[0] == kActionDim;
  const bool chunk = a.shape.size() == 2 && a.shape[0] >= 1 && a.shape[1] == kActionDim;
  if (!single && !chunk) {
    throw InputError(where + "expected shape (" + std::to_string(kActionDim) + ",) or (H," +
                     std::to_string(kActionDim) + ") with H >= 1, got " + ShapeString(a.shape));
  }
  a.Validate(std::string(context) + ": actions");
  const std::vector<double> values = a.AsFloat64();
  ActionChunk out;
  out.actions.resize(values.size() / kActionDim);
  for (size_t i = 0; i < out.actions.size(); ++i) {
    for (int j = 0; j < kActionDim; ++j) out.actions[i][j] = values[i * kActionDim + j];
  }
  reply.erase(it);
  out.extra = std::move(reply);
  return out;
}

void ValidateActions(const ActionChunk& chunk, std::string_view context) {
  for (size_t i = 0; i < chunk.actions.size(); ++i) {
    for (int j = 0; j < kActionDim; ++j) {
      const double x = chunk.actions[i][j];
      if (std::isfinite(x)) continue;
      throw Error(std::string(context) + ": " + (std::isnan(x) ? "NaN" : "infinity") +
                  " in actions[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  }
}

void Policy::Submit(std::vector<Observation> observations) {
  answered_.clear();
  for (const Observation& o : observations) {
    BatchReply r;
    try {
      r.chunk = Act(o);
    } catch (const Error& e) {
      r.error = e.what();
    }
    answered_.push_back(std::move(r));
  }
}

std::vector<BatchReply> Policy::Collect() { return std::exchange(answered_, {}); }

}  // namespace axisbench::policy
