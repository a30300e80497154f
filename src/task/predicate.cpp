#include "axisbench/task/predicate.hpp"

#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/core/resources.hpp"
#include "axisbench/sim/urdf.hpp"
#include "axisbench/task/task_spec.hpp"
#include "predicates/builtin.hpp"

namespace axisbench::task {
namespace {

using core::FieldList;
using core::FieldScope;
using core::Json;
using core::JsonPath;

// The built-in rows, in the order error messages list them. A new built-in predicate is one
// file in predicates/ and one row here.
constexpr PredicateType (*kBuiltins[])() = {
    predicates::Contact, predicates::Lift,   predicates::Place, predicates::Joint,
    predicates::Upright, predicates::Inside, predicates::Cover, predicates::All,
    predicates::TcpNear, predicates::Grasped, predicates::Over,  predicates::ReleasedRow,
};

struct Table {
  std::vector<std::unique_ptr<PredicateType>> rows;  // stable addresses for FindPredicate
  size_t builtins = 0;
};

Table& Rows() {
  static Table table = [] {
    Table t;
    for (auto make : kBuiltins) t.rows.push_back(std::make_unique<PredicateType>(make()));
    t.builtins = t.rows.size();
    return t;
  }();
  return table;
}

// The fields every predicate has (hold_steps only at the top).
const FieldList<SuccessSpec>& CommonFields() {
  static const FieldList<SuccessSpec> list =
      FieldList<SuccessSpec>()
          .Number("contact_distance", &SuccessSpec::contact_distance,
                  core::Range::Closed(0.0, 0.05), "m, a gap below this counts as touching")
          .Int("hold_steps", &SuccessSpec::hold_steps, 1, kMaxTaskSteps,
               "consecutive control steps the condition must hold");
  return list;
}

std::string NameList() {
  std::string out;
  for (const auto& n : PredicateNames()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

void RegisterPredicate(PredicateType type) {
  if (type.name.empty() || !type.keys || !type.read || !type.write || !type.validate ||
      !type.satisfied) {
    throw InternalError("RegisterPredicate: '" + type.name +
                        "' needs a name, keys, read, write, validate and satisfied");
  }
  if (FindPredicate(type.name) != nullptr) {
    throw InternalError("RegisterPredicate: '" + type.name + "' is registered already");
  }
  Rows().rows.push_back(std::make_unique<PredicateType>(std::move(type)));
}

void UnregisterPredicate(const std::string& name) {
  Table& t = Rows();
  for (size_t i = t.builtins; i < t.rows.size(); ++i) {
    if (t.rows[i]->name == name) {
      t.rows.erase(t.rows.begin() + static_cast<long>(i));
      return;
    }
  }
}

const PredicateType* FindPredicate(const std::string& name) {
  for (const auto& row : Rows().rows) {
    if (row->name == name) return row.get();
  }
  return nullptr;
}

const PredicateType& PredicateOf(const SuccessSpec& spec) {
  const PredicateType* row = FindPredicate(spec.type);
  if (row == nullptr) throw InternalError("success: no predicate type '" + spec.type + "'");
  return *row;
}

std::vector<std::string> PredicateNames() {
  std::vector<std::string> names;
  for (const auto& row : Rows().rows) names.push_back(row->name);
  return names;
}

SuccessSpec ReadSuccessFields(const JsonPath& j, bool nested) {
  if (!j.value().is_object()) j.Fail("expected an object with a `type`");
  const JsonPath type = j["type"];
  SuccessSpec s;
  s.type = type.String();
  const PredicateType* row = FindPredicate(s.type);
  if (row == nullptr) {
    type.Fail("unknown success type \"" + s.type + "\" (" + NameList() + ")");
  }
  // The keys of every type, then those of this one.
  std::vector<std::string> keys = {"type", "contact_distance"};
  for (auto& k : row->keys()) keys.push_back(std::move(k));
  if (!nested) keys.push_back("hold_steps");
  if (nested && j.Has("hold_steps")) {
    j["hold_steps"].Fail("a member of `all` takes no hold_steps; set it on the `all`");
  }
  j.RequireKeys(std::vector<std::string_view>(keys.begin(), keys.end()));
  CommonFields().ReadFields(j, &s);
  row->read(j, s.params);
  return s;
}

void ResolveSuccess(const SuccessSpec& spec, const TaskSpec& task, const FieldScope& scope) {
  const PredicateType& row = PredicateOf(spec);
  if (row.resolve) row.resolve(spec, task, scope);
}

SuccessSpec ReadSuccess(const JsonPath& j, const TaskSpec& task, bool nested) {
  SuccessSpec s = ReadSuccessFields(j, nested);
  ResolveSuccess(s, task, FieldScope(j));
  return s;
}

Json SuccessToJson(const SuccessSpec& spec, bool nested) {
  Json j = Json::object();
  j["type"] = spec.type;
  CommonFields().WriteObject(&spec, j);
  if (nested) j.erase("hold_steps");
  PredicateOf(spec).write(spec.params, j);
  return j;
}

void ValidateSuccessFields(const SuccessSpec& spec, const FieldScope& scope, bool nested) {
  const PredicateType* row = FindPredicate(spec.type);
  if (row == nullptr) {
    scope.Fail("type", "unknown success type \"" + spec.type + "\" (" + NameList() + ")");
  }
  CommonFields().Validate(spec, scope);
  if (nested && spec.hold_steps != 1) {
    scope.Fail("hold_steps", "a member of `all` takes no hold_steps; set it on the `all`");
  }
  row->validate(spec.params, scope);
}

void ValidateSuccess(const SuccessSpec& spec, const TaskSpec& task, const FieldScope& scope,
                     bool nested) {
  ValidateSuccessFields(spec, scope, nested);
  ResolveSuccess(spec, task, scope);
}

ExpertRole ExpertRoleOf(const SuccessSpec& spec, const TaskSpec& task) {
  const PredicateType& row = PredicateOf(spec);
  return row.expert ? row.expert(spec, task) : ExpertRole{};
}

std::vector<const SuccessSpec*> ExpertStages(const SuccessSpec& spec) {
  const PredicateType& row = PredicateOf(spec);
  if (row.stages) return row.stages(spec);
  return {&spec};
}

namespace predicates {

void RequireObject(const TaskSpec& task, const std::string& name, const FieldScope& scope,
                   const char* key) {
  if (task.ObjectIndex(name) < 0) scope.Fail(key, "no object named '" + name + "' in `objects`");
}

int RequireObjectOrArticulated(const TaskSpec& task, const std::string& object,
                               const std::string& articulated, const FieldScope& scope) {
  if (object.empty() == articulated.empty()) {
    scope.Fail("object", "give exactly one of `object` and `articulated`");
  }
  if (!object.empty()) {
    RequireObject(task, object, scope, "object");
    return -1;
  }
  const int a = task.ArticulatedIndex(articulated);
  if (a < 0) {
    scope.Fail("articulated", "no articulated object named '" + articulated + "' in `articulated`");
  }
  return a;
}

void RequireArticulatedLink(const TaskSpec& task, int articulated, const std::string& link,
                            const FieldScope& scope, const char* key) {
  const auto urdf = core::ResolveResource(task.articulated[articulated].spec.urdf);
  for (const auto& l : sim::LoadUrdf(urdf).links) {
    if (l.name == link) return;
  }
  scope.Fail(key, "no link '" + link + "' in " + urdf.string());
}

void RequireTarget(const TaskSpec& task, const std::string& object, const std::string& target,
                   const FieldScope& scope) {
  RequireObject(task, target, scope, "target");
  if (target == object) scope.Fail("target", "the target must differ from the object");
}

}  // namespace predicates
}  // namespace axisbench::task
