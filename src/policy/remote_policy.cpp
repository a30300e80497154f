#include "axisbench/policy/remote_policy.hpp"

namespace axisbench::policy {

RemotePolicy::RemotePolicy(std::string url, ClientOptions options)
    : client_(std::move(url), options) {}

ActionChunk RemotePolicy::Act(const Observation& observation) {
  return ParseActionChunk(client_.Infer(observation), "policy reply");
}

}  // namespace axisbench::policy
