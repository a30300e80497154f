#include "common/errors.hpp"
#include "axisbench/policy/policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "axisbench/core/error.hpp"

namespace axisbench::policy {
namespace {

using axisbench::testing::MessageOf;

TEST(PolicyActions, SingleActionAndChunksParse) {
  const std::vector<float> one = {0.1f, 0.2f, 0.3f, 0.0f, 0.0f, 0.5f, -1.0f};
  ActionChunk c = ParseActionChunk({{"actions", NdArray::FromFloat32({7}, one)}});
  ASSERT_EQ(c.actions.size(), 1u);
  EXPECT_EQ(c.actions[0][6], -1.0);
  EXPECT_EQ(c.actions[0][0], static_cast<double>(0.1f));

  std::vector<double> many(3 * 7);
  for (size_t i = 0; i < many.size(); ++i) many[i] = static_cast<double>(i);
  c = ParseActionChunk(
      {{"actions", NdArray::FromFloat64({3, 7}, many)}, {"server_timing", Map{{"infer_ms", 1.5}}}});
  ASSERT_EQ(c.actions.size(), 3u);
  EXPECT_EQ(c.actions[2][0], 14.0);  // row 2, column 0
  EXPECT_EQ(c.actions[1][6], 13.0);
  EXPECT_EQ(c.extra.count("actions"), 0u);
  EXPECT_EQ(c.extra.at("server_timing").AsMap().at("infer_ms").AsDouble(), 1.5);
}

TEST(PolicyActions, BadRepliesNameWhatIsWrong) {
  EXPECT_EQ(MessageOf<InputError>([] {
              ParseActionChunk({{"foo", 1}});
            }),
            "policy reply: no \"actions\" in the reply (keys: foo)");
  EXPECT_EQ(MessageOf<InputError>([] {
              ParseActionChunk({{"actions", "x"}});
            }),
            "policy reply: actions: expected an ndarray, got string \"x\"");
  EXPECT_EQ(MessageOf<InputError>([] {
              ParseActionChunk({{"actions", NdArray::FromFloat32({3, 5}, std::vector<float>(15))}});
            }),
            "policy reply: actions: expected shape (7,) or (H,7) with H >= 1, got [3,5]");
  EXPECT_EQ(MessageOf<InputError>([] {
              ParseActionChunk({{"actions", NdArray::FromFloat32({0, 7}, std::vector<float>())}});
            }),
            "policy reply: actions: expected shape (7,) or (H,7) with H >= 1, got [0,7]");
  EXPECT_EQ(MessageOf<InputError>([] {
              ParseActionChunk({{"actions", NdArray{"<i4", {7}, std::vector<uint8_t>(28)}}});
            }),
            "policy reply: actions: expected dtype <f4 or <f8, got <i4");
}

TEST(PolicyActions, NonFiniteActionsAreReturnedThenRefusedByValidate) {
  std::vector<double> v(2 * 7, 0.0);
  v[9] = std::numeric_limits<double>::quiet_NaN();
  const ActionChunk c = ParseActionChunk({{"actions", NdArray::FromFloat64({2, 7}, v)}});
  EXPECT_TRUE(std::isnan(c.actions[1][2]));
  EXPECT_EQ(MessageOf<Error>([&] { ValidateActions(c); }), "policy reply: NaN in actions[1][2]");
  ActionChunk inf;
  inf.actions = {Action{0, 0, 0, 0, 0, 0, std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(MessageOf<Error>([&] { ValidateActions(inf, "p"); }), "p: infinity in actions[0][6]");
  ActionChunk fine;
  fine.actions = {Action{}};
  EXPECT_NO_THROW(ValidateActions(fine));
}

}  // namespace
}  // namespace axisbench::policy
