#pragma once
// The success predicates as a type table (after MuJoCo's plugin rows): each predicate type is
// one row -- its name, the field list of its own parameter struct (core/fields.hpp), its checks
// of the names it refers to against the task, its test on the world state, and what the
// scripted expert's plan needs of it -- registered once. Nothing else switches over predicate
// types: the task loader, the success test and the expert all go through the row.
//
// Built-in rows (predicates.hpp holds their parameter structs; src/task/predicates/ one file
// each; the list of them in predicate.cpp): contact, lift, place, joint, upright, inside, cover,
// all. A new predicate is one file (parameter struct, field list, functions, a
// PredicateRow<P>) and one registration: a row in that list, or RegisterPredicate (a test, a
// plugin) before tasks naming it are loaded.
//
// JSON: {"type": <name>, "contact_distance": m, "hold_steps": n, <the type's parameters>}.
// `hold_steps` only at the top (not in a member of `all`). tasks/README.md documents the keys.

#include <any>
#include <functional>
#include <string>
#include <typeinfo>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/core/fields.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/sim/world.hpp"

namespace axisbench::task {

struct TaskSpec;

// The success predicate of a task (or a member of an `all`). Instantaneous conditions (Success
// in success.hpp) must hold for `hold_steps` consecutive control steps (SuccessTracker).
struct SuccessSpec {
  std::string type = "contact";    // a registered predicate's name
  double contact_distance = 1e-3;  // m, a gap below this counts as touching
  int hold_steps = 1;              // consecutive control steps the condition must hold
  std::any params;                 // the type's parameter struct (empty: its defaults)

  // The parameters as the type's struct P (ContactParams for "contact", ...; P's defaults if
  // empty); throws InternalError if they are another type's. The mutable form stores P{}
  // first if empty.
  template <typename P>
  const P& Params() const {
    static const P kDefaults{};
    if (!params.has_value()) return kDefaults;
    const P* p = std::any_cast<P>(&params);
    if (p == nullptr) {
      throw InternalError("success '" + type + "': parameters are not " + typeid(P).name());
    }
    return *p;
  }
  template <typename P>
  P& Params() {
    if (!params.has_value()) params = P{};
    P* p = std::any_cast<P>(&params);
    if (p == nullptr) {
      throw InternalError("success '" + type + "': parameters are not " + typeid(P).name());
    }
    return *p;
  }
};

// What the scripted expert does for a predicate (expert.hpp describes each plan).
enum class ExpertPlan {
  kNone,          // the expert has no plan for it
  kGraspAndHold,  // approach, descend, close, lift, hold: `object`
  kPickAndPlace,  // ... lift, carry, lower, release, retreat: `object` onto `target`
  kJoint,         // grasp the handle link of `articulated`; pull, or turn (turn_deg != 0)
  kTipUpright,    // grasp a pot's handle, tip it up about its bottom edge, release, back out
  kStages,        // a sequence of member predicates (ExpertStages), one stage each
};

// The expert's view of one predicate.
struct ExpertRole {
  ExpertPlan plan = ExpertPlan::kNone;
  std::string object;           // the object grasped (kGraspAndHold, kPickAndPlace, kTipUpright)
  std::string target;           // kPickAndPlace: an object, or an articulated object ...
  std::string target_link;      // ... with this link's origin as the centre of the target disc
  bool into_container = false;  // kPickAndPlace: lowered onto the target container's floor, in
                                // equal slots shared by the stages into the same container
  std::string articulated;      // kJoint
  std::string refusal;          // non-empty: why the expert cannot do it (a message)
};

// One predicate type, type-erased over its parameter struct; PredicateRow<P> builds it.
struct PredicateType {
  std::string name;
  std::string doc;  // one line: what holds when it is satisfied
  // The parameter keys of the JSON object, in order (for the allowed-key list).
  std::function<std::vector<std::string>()> keys;
  // Reads the parameters of `json` (no unknown-key check: the caller does it) into params.
  std::function<void(const core::JsonPath& json, std::any& params)> read;
  // Writes the parameters into `out` (the object that also holds type, contact_distance).
  std::function<void(const std::any& params, core::Json& out)> write;
  // Checks the parameters' ranges (a struct built in code), in Read's words.
  std::function<void(const std::any& params, const core::FieldScope& scope)> validate;
  // Checks the names the parameters refer to against `task` (optional). `scope.json()` is the
  // predicate's JSON object when reading, null when validating a spec built in code.
  std::function<void(const SuccessSpec& spec, const TaskSpec& task, const core::FieldScope& scope)>
      resolve;
  // Whether the condition holds in the world's current state (one instant).
  std::function<bool(const SuccessSpec& spec, const sim::World& world)> satisfied;
  // What the expert's plan needs of it (optional: kNone without).
  std::function<ExpertRole(const SuccessSpec& spec, const TaskSpec& task)> expert;
  // kStages: the member predicates, in order (optional).
  std::function<std::vector<const SuccessSpec*>(const SuccessSpec& spec)> stages;
};

// The row of a predicate with parameter struct P: the field list gives keys, read, write and
// validate; the functions get the spec (spec.Params<P>() for the parameters).
template <typename P>
PredicateType PredicateRow(
    std::string name, std::string doc, const core::FieldList<P>& fields,
    std::function<bool(const SuccessSpec&, const sim::World&)> satisfied,
    std::function<void(const SuccessSpec&, const TaskSpec&, const core::FieldScope&)> resolve,
    std::function<ExpertRole(const SuccessSpec&, const TaskSpec&)> expert = {}) {
  PredicateType t;
  t.name = std::move(name);
  t.doc = std::move(doc);
  const core::FieldList<P>* list = &fields;
  t.keys = [list] { return list->Keys(); };
  t.read = [list](const core::JsonPath& j, std::any& params) {
    P p{};
    list->ReadFields(j, &p);
    params = std::move(p);
  };
  t.write = [list](const std::any& params, core::Json& out) {
    static const P kDefaults{};
    const P* p = params.has_value() ? std::any_cast<P>(&params) : &kDefaults;
    AXB_CHECK(p != nullptr, "predicate parameters of another type");
    list->WriteObject(p, out);
  };
  t.validate = [list](const std::any& params, const core::FieldScope& scope) {
    static const P kDefaults{};
    const P* p = params.has_value() ? std::any_cast<P>(&params) : &kDefaults;
    AXB_CHECK(p != nullptr, "predicate parameters of another type");
    list->Validate(*p, scope);
  };
  t.resolve = std::move(resolve);
  t.satisfied = std::move(satisfied);
  t.expert = std::move(expert);
  return t;
}

// Adds a row to the table. Throws InternalError if its name is taken or a required function
// (keys, read, write, validate, satisfied) is missing. Not thread-safe against lookups: call
// before loading tasks that name it.
void RegisterPredicate(PredicateType type);

// Removes a row RegisterPredicate added (a test cleaning up); built-in rows stay.
void UnregisterPredicate(const std::string& name);

// The row named `name`, or null.
const PredicateType* FindPredicate(const std::string& name);
// The row of `spec.type`; throws InternalError if there is none.
const PredicateType& PredicateOf(const SuccessSpec& spec);
// The registered names, in registration order (built-ins first).
std::vector<std::string> PredicateNames();

// A spec of type `name` with parameters `params` (the type's struct).
template <typename P>
SuccessSpec MakeSuccess(std::string name, P params, int hold_steps = 1) {
  SuccessSpec s;
  s.type = std::move(name);
  s.hold_steps = hold_steps;
  s.params = std::move(params);
  return s;
}

// Reads a predicate object: `type` (a registered name), contact_distance, hold_steps (unless
// `nested`, a member of an `all`) and the type's parameters, then the type's reference checks
// against `task`. Throws InputError naming the source and key path.
SuccessSpec ReadSuccess(const core::JsonPath& json, const TaskSpec& task, bool nested);

// The predicate as JSON in the layout ReadSuccess reads (every parameter written).
core::Json SuccessToJson(const SuccessSpec& spec, bool nested);

// Checks a spec built in code: ranges of the common and the type's fields, then the type's
// reference checks. Throws InputError "<scope>: <key>: <what>".
void ValidateSuccess(const SuccessSpec& spec, const TaskSpec& task, const core::FieldScope& scope,
                     bool nested);

// The parts of ReadSuccess and ValidateSuccess, for predicates with member predicates (all):
// reading without the reference checks, the reference checks alone, the range checks alone.
SuccessSpec ReadSuccessFields(const core::JsonPath& json, bool nested);
void ResolveSuccess(const SuccessSpec& spec, const TaskSpec& task, const core::FieldScope& scope);
void ValidateSuccessFields(const SuccessSpec& spec, const core::FieldScope& scope, bool nested);

// The expert's view of `spec` (ExpertPlan::kNone for a type without an expert hook).
ExpertRole ExpertRoleOf(const SuccessSpec& spec, const TaskSpec& task);
// The stages the expert runs for `spec`: its members for a kStages type, else `spec` itself.
std::vector<const SuccessSpec*> ExpertStages(const SuccessSpec& spec);

}  // namespace axisbench::task
