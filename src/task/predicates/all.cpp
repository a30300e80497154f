// all: every member predicate at once; the expert runs the members as stages, in order.
#include <nlohmann/json.hpp>

#include "axisbench/task/success.hpp"
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

using core::Json;
using core::JsonPath;

const core::FieldList<AllParams>& Fields() {
  static const core::FieldList<AllParams> list =
      core::FieldList<AllParams>()
          .Custom<std::vector<SuccessSpec>>(
              "all", &AllParams::all,
              [](const JsonPath& j, std::vector<SuccessSpec>& members) {
                if (!j.value().is_array() || j.size() == 0) {
                  j.Fail("expected a non-empty array of predicates");
                }
                members.clear();
                for (size_t k = 0; k < j.size(); ++k) {
                  members.push_back(ReadSuccessFields(j[k], /*nested=*/true));
                }
              },
              [](const std::vector<SuccessSpec>& members) {
                Json a = Json::array();
                for (const SuccessSpec& m : members) a.push_back(SuccessToJson(m, true));
                return a;
              },
              [](const std::vector<SuccessSpec>& members, const core::FieldScope& scope) {
                if (members.empty()) scope.Fail("expected a non-empty array of predicates");
                for (size_t k = 0; k < members.size(); ++k) {
                  ValidateSuccessFields(members[k], scope.Child(k), /*nested=*/true);
                }
              },
              "the conjoined predicates (no hold_steps of their own)")
          .Required();
  return list;
}

}  // namespace

PredicateType All() {
  PredicateType t = PredicateRow<AllParams>(
      "all", "every member of `all` at once", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const std::vector<SuccessSpec>& members = s.Params<AllParams>().all;
        for (const SuccessSpec& c : members) {
          if (!Success(c, w)) return false;
        }
        return !members.empty();
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        const std::vector<SuccessSpec>& members = s.Params<AllParams>().all;
        for (size_t k = 0; k < members.size(); ++k) {
          if (const JsonPath* j = scope.json(); j != nullptr) {
            const JsonPath member = (*j)["all"][k];
            ResolveSuccess(members[k], task, core::FieldScope(member));
          } else {
            ResolveSuccess(members[k], task, scope.Child("all").Child(k));
          }
        }
      },
      [](const SuccessSpec&, const TaskSpec&) {
        ExpertRole r;
        r.plan = ExpertPlan::kStages;
        return r;
      });
  t.stages = [](const SuccessSpec& s) {
    std::vector<const SuccessSpec*> out;
    for (const SuccessSpec& m : s.Params<AllParams>().all) out.push_back(&m);
    return out;
  };
  return t;
}

}  // namespace axisbench::task::predicates
