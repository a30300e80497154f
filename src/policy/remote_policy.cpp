#include "axisbench/policy/remote_policy.hpp"

#include "axisbench/core/error.hpp"

namespace axisbench::policy {

RemotePolicy::RemotePolicy(std::string url, ClientOptions options)
    : client_(std::move(url), options) {}

RemotePolicy::RemotePolicy(std::string url, ClientOptions options, bool batched)
    : client_(std::move(url), options), batched_(batched) {}

ActionChunk RemotePolicy::Act(const Observation& observation) {
  return ParseActionChunk(client_.Infer(observation), "policy reply");
}

void RemotePolicy::Submit(std::vector<Observation> observations) {
  AXB_CHECK(batched_ || observations.size() == 1,
            "an unbatched RemotePolicy submits one observation at a time");
  submitted_ = observations.size();
  failure_.clear();
  try {
    if (batched_) {
      Array batch;
      batch.reserve(observations.size());
      for (Observation& o : observations) batch.emplace_back(std::move(o));
      client_.Send(Map{{"batch", Value(std::move(batch))}});
    } else {
      client_.Send(observations.front());
    }
  } catch (const Error& e) {
    failure_ = e.what();
  }
}

std::vector<BatchReply> RemotePolicy::Collect() {
  std::vector<BatchReply> out(submitted_);
  const auto fail_all = [&](const std::string& why) {
    for (BatchReply& r : out) r.error = why;
    return out;
  };
  if (!failure_.empty()) return fail_all(failure_);
  Map reply;
  try {
    reply = client_.Receive();
  } catch (const Error& e) {
    return fail_all(e.what());
  }
  if (!batched_) {
    try {
      out.front().chunk = ParseActionChunk(std::move(reply), "policy reply");
    } catch (const Error& e) {
      out.front().error = e.what();
    }
    return out;
  }
  const auto it = reply.find("batch");
  if (it == reply.end() || !it->second.is_array()) {
    return fail_all("policy reply: expected \"batch\": an array of replies, got " +
                    (it == reply.end() ? std::string("no \"batch\"") : it->second.Describe()));
  }
  Array& entries = it->second.AsArray();
  if (entries.size() != submitted_) {
    return fail_all("policy reply: \"batch\" has " + std::to_string(entries.size()) +
                    " replies for " + std::to_string(submitted_) + " observations");
  }
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string context = "policy reply: batch[" + std::to_string(i) + "]";
    try {
      if (!entries[i].is_map()) throw InputError(context + ": expected a map, got " + entries[i].Describe());
      out[i].chunk = ParseActionChunk(std::move(entries[i].AsMap()), context);
    } catch (const Error& e) {
      out[i].error = e.what();
    }
  }
  return out;
}

}  // namespace axisbench::policy
