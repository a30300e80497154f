#pragma once
// The policy interface the episode runner talks to, and the action chunk it gets back.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "axisbench/policy/value.hpp"

namespace axisbench::policy {

// What a policy sees: named entries as DESIGN.md's "Observation sent to a policy" lists them
// ("observation/image" -> H×W×3 "|u1" NdArray, "observation/state" -> "<f4" NdArray,
// "prompt" -> string, ...). Built by the caller; sent as one msgpack map.
using Observation = Map;

// Entries per action: [dx, dy, dz, droll, dpitch, dyaw, gripper] (metres in the base frame,
// axis-angle radians about base-frame axes, gripper in [-1, 1], -1 open).
inline constexpr int kActionDim = 7;
using Action = std::array<double, kActionDim>;

// A policy's answer to one observation: H >= 1 actions to execute in order, and whatever else
// the reply held (e.g. "server_timing").
struct ActionChunk {
  std::vector<Action> actions;
  Map extra;
};

// Reads a policy reply: `actions` must be a float32 or float64 ndarray of shape (7,) (one
// action) or (H, 7) with H >= 1; every other key goes to `extra`. Values are returned as
// they are, NaN included (see ValidateActions). Throws InputError "<context>: actions: ..."
// naming what is missing or the bad dtype or shape, e.g. "policy reply: actions: expected
// shape (7,) or (H,7) with H >= 1, got [3,5]".
ActionChunk ParseActionChunk(Map reply, std::string_view context = "policy reply");

// Throws Error "<context>: NaN in actions[i][j]" (or "infinity in ...") for the first
// non-finite entry. Kept apart from parsing so that the caller decides: the episode runner
// records it as the episode's error.
void ValidateActions(const ActionChunk& chunk, std::string_view context = "policy reply");

// One observation's answer within a batch: its chunk, or why it has none (the chunk is then
// empty). Non-finite actions are returned as they are (see ValidateActions).
struct BatchReply {
  ActionChunk chunk;
  std::string error;
};

// A policy: in-process, or a server reached over the network (RemotePolicy).
class Policy {
 public:
  virtual ~Policy() = default;

  // The actions for `observation`. Throws Error (a network failure, a server error, a timeout)
  // or InputError (a malformed reply).
  virtual ActionChunk Act(const Observation& observation) = 0;

  // Called before each episode. A policy with memory forgets it.
  virtual void Reset() = 0;

  // What the policy says about itself (for a server: the metadata frame it sent).
  virtual const Map& metadata() const = 0;

  // Several observations answered together, in two halves so that the caller can work while
  // they are at the server: Submit() hands them over and does not throw; Collect() returns one
  // reply per submitted observation, in order, each failure (the whole request's, or one
  // entry's) as that entry's error. One batch at a time: Submit, Collect, Submit, ...
  // The default answers each entry with Act() inside Submit.
  virtual void Submit(std::vector<Observation> observations);
  virtual std::vector<BatchReply> Collect();

 private:
  std::vector<BatchReply> answered_;  // the default Submit's replies, until Collect
};

}  // namespace axisbench::policy
