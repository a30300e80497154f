#include "axisbench/core/fields.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "common/errors.hpp"

namespace axisbench::core {
namespace {

using axisbench::testing::MessageOf;

enum class Colour { kRed, kBlue };

struct Finger {
  std::string link = "finger";
  double length = 0.05;  // m

  bool operator==(const Finger&) const = default;
};

struct Inner {
  int count = 3;

  bool operator==(const Inner&) const = default;
};

struct Sample {
  double width = 0.08;  // m
  std::optional<double> fov_deg = 60.0;
  int steps = 8;
  bool closed = false;
  std::string name = "gripper";
  std::vector<double> offsets;
  Eigen::Vector2d xy = Eigen::Vector2d(0.5, 0.0);
  Eigen::Vector3d target = Eigen::Vector3d(0.1, 0.2, 0.3);
  Eigen::Vector4f rgba = Eigen::Vector4f(0.5f, 0.25f, 0.125f, 1.0f);
  Colour colour = Colour::kRed;
  Inner inner;  // its keys sit in Sample's object
  Finger finger;
  std::vector<Finger> fingers;
  double lo = 0.0, hi = 1.0;  // a pair with lo <= hi, under "span" as [lo, hi]
  int tail = 1;               // under the group "extra"

  bool operator==(const Sample&) const = default;
};

const FieldList<Finger>& FingerFields() {
  static const FieldList<Finger> list =
      FieldList<Finger>()
          .String("link", &Finger::link, kNonEmpty, "URDF link")
          .Number("length", &Finger::length, Range::Positive(0.2), "m")
          .Required();
  return list;
}

const FieldList<Inner>& InnerFields() {
  static const FieldList<Inner> list = FieldList<Inner>().Int("count", &Inner::count, 1, 10);
  return list;
}

const FieldList<Sample>& ExtraFields() {
  static const FieldList<Sample> list = FieldList<Sample>().Int("tail", &Sample::tail, 0, 5);
  return list;
}

const FieldList<Sample>& SampleFields() {
  static const FieldList<Sample> list =
      FieldList<Sample>()
          .Number("width", &Sample::width, Range::Closed(0.0, 0.2), "m between the pads")
          .Number("fov_deg", &Sample::fov_deg, Range::Closed(1.0, 179.0), "degrees")
          .When([](const Sample& s) { return s.closed == false; })
          .Int("steps", &Sample::steps, 1, 1000, "control steps")
          .Bool("closed", &Sample::closed)
          .String("name", &Sample::name, kNonEmpty)
          .Numbers("offsets", &Sample::offsets, Range::Closed(-1.0, 1.0), 0, "m")
          .Vector("xy", &Sample::xy, Range::Closed(-10.0, 10.0), "m")
          .Vector("target", &Sample::target, Range::Any(), "m")
          .Vector("rgba", &Sample::rgba, Range::Closed(0.0, 1.0))
          .Choice("colour", &Sample::colour, {{Colour::kRed, "red"}, {Colour::kBlue, "blue"}})
          .Inline(&Sample::inner, InnerFields())
          .Struct("finger", &Sample::finger, FingerFields())
          .Array("fingers", &Sample::fingers, FingerFields())
          .Custom(
              "span",
              [](const JsonPath& j, Sample& s) {
                s.lo = j[size_t{0}].Number();
                s.hi = j[size_t{1}].Number();
              },
              [](const Sample& s) {
                return Json::array({s.lo, s.hi});
              },
              [](const Sample& s, const FieldScope& scope) {
                if (s.lo > s.hi) scope.Fail("span", "lo exceeds hi");
              })
          .Group("extra", ExtraFields())
          .Check([](const Sample& s, const FieldScope& scope) {
            if (s.closed && s.width > 0.1) scope.Fail("width", "too wide to be closed");
          });
  return list;
}

Sample ReadSample(const std::string& text) {
  const Json j = Json::parse(text);
  return SampleFields().Read(JsonPath(j, "s.json"));
}

std::string ReadError(const std::string& text) {
  return MessageOf([&] { ReadSample(text); });
}

TEST(FieldListTest, MissingKeysKeepTheStructsInitialisers) {
  EXPECT_EQ(ReadSample("{}"), Sample{});
}

TEST(FieldListTest, ReadsEveryKind) {
  const Sample s = ReadSample(R"({
    "width": 0.1, "fov_deg": 90, "steps": 20, "closed": false, "name": "g2",
    "offsets": [0.1, -0.2], "xy": [1, 2], "target": [3, 4, 5], "rgba": [0, 0.5, 1, 1],
    "colour": "blue", "count": 7, "finger": {"link": "f", "length": 0.1},
    "fingers": [{"length": 0.02}, {"link": "b", "length": 0.03}], "span": [0.2, 0.4],
    "extra": {"tail": 4}})");
  EXPECT_DOUBLE_EQ(s.width, 0.1);
  ASSERT_TRUE(s.fov_deg.has_value());
  EXPECT_DOUBLE_EQ(*s.fov_deg, 90.0);
  EXPECT_EQ(s.steps, 20);
  EXPECT_EQ(s.name, "g2");
  EXPECT_EQ(s.offsets, (std::vector<double>{0.1, -0.2}));
  EXPECT_EQ(s.xy, Eigen::Vector2d(1, 2));
  EXPECT_EQ(s.target, Eigen::Vector3d(3, 4, 5));
  EXPECT_EQ(s.rgba, Eigen::Vector4f(0, 0.5f, 1, 1));
  EXPECT_EQ(s.colour, Colour::kBlue);
  EXPECT_EQ(s.inner.count, 7);
  EXPECT_EQ(s.finger, (Finger{"f", 0.1}));
  ASSERT_EQ(s.fingers.size(), 2u);
  EXPECT_EQ(s.fingers[0], (Finger{"finger", 0.02}));  // link from Finger's initialiser
  EXPECT_EQ(s.fingers[1], (Finger{"b", 0.03}));
  EXPECT_DOUBLE_EQ(s.lo, 0.2);
  EXPECT_DOUBLE_EQ(s.hi, 0.4);
  EXPECT_EQ(s.tail, 4);
}

TEST(FieldListTest, WriteReadsBackToAnEqualStruct) {
  Sample s;
  s.width = 0.15;
  s.offsets = {0.5};
  s.colour = Colour::kBlue;
  s.inner.count = 2;
  s.fingers = {Finger{"a", 0.01}};
  s.tail = 3;
  const Json j = SampleFields().Write(s);
  EXPECT_EQ(SampleFields().Read(JsonPath(j, "written")), s);
  // Inline keys sit in the object; groups and structs nest; When() leaves fov_deg out once
  // closed.
  EXPECT_EQ(j.at("count"), 2);
  EXPECT_EQ(j.at("extra").at("tail"), 3);
  EXPECT_EQ(j.at("finger").at("link"), "finger");
  EXPECT_EQ(j.at("colour"), "blue");
  EXPECT_TRUE(j.contains("fov_deg"));
  s.closed = true;
  s.width = 0.05;
  EXPECT_FALSE(SampleFields().Write(s).contains("fov_deg"));
  // An unset optional is not written either.
  s.closed = false;
  s.fov_deg.reset();
  EXPECT_FALSE(SampleFields().Write(s).contains("fov_deg"));
}

TEST(FieldListTest, KeysAreListedInOrderWithInlineKeysInPlace) {
  const std::vector<std::string> expected = {"width",   "fov_deg", "steps",   "closed", "name",
                                             "offsets", "xy",      "target",  "rgba",   "colour",
                                             "count",   "finger",  "fingers", "span",   "extra"};
  EXPECT_EQ(SampleFields().Keys(), expected);
}

TEST(FieldListTest, ReadErrorsNameSourceKeyPathAndValue) {
  EXPECT_EQ(ReadError(R"({"colour": "red", "wdith": 1})"),
            "s.json: wdith: unknown key (allowed: width, fov_deg, steps, closed, name, offsets, "
            "xy, target, rgba, colour, count, finger, fingers, span, extra)");
  EXPECT_EQ(ReadError(R"({"finger": {"lenght": 0.1}})"),
            "s.json: finger.lenght: unknown key (allowed: link, length)");
  EXPECT_EQ(ReadError(R"({"width": "wide"})"), "s.json: width: expected a number, got \"wide\"");
  EXPECT_EQ(ReadError(R"({"width": -0.5})"), "s.json: width: value -0.5 out of range [0, 0.2]");
  EXPECT_EQ(ReadError(R"({"steps": 10.5})"), "s.json: steps: expected an integer, got 10.5");
  EXPECT_EQ(ReadError(R"({"steps": 0})"), "s.json: steps: value 0 out of range [1, 1000]");
  EXPECT_EQ(ReadError(R"({"closed": "yes"})"),
            "s.json: closed: expected true or false, got \"yes\"");
  EXPECT_EQ(ReadError(R"({"name": ""})"), "s.json: name: must not be empty");
  EXPECT_EQ(ReadError(R"({"offsets": [0.1, 2]})"),
            "s.json: offsets[1]: value 2 out of range [-1, 1]");
  EXPECT_EQ(ReadError(R"({"xy": [1]})"), "s.json: xy: expected an array of 2 numbers, got [1]");
  EXPECT_EQ(ReadError(R"({"rgba": [0, 0, 2, 1]})"), "s.json: rgba[2]: value 2 out of range [0, 1]");
  EXPECT_EQ(ReadError(R"({"colour": "green"})"),
            "s.json: colour: expected \"red\" or \"blue\", got \"green\"");
  EXPECT_EQ(ReadError(R"({"count": 11})"), "s.json: count: value 11 out of range [1, 10]");
  EXPECT_EQ(ReadError(R"({"finger": {"link": "f"}})"),
            "s.json: finger.length: required key is missing");
  EXPECT_EQ(ReadError(R"({"finger": {"length": 0}})"),
            "s.json: finger.length: value 0 out of range (0, 0.2]");
  EXPECT_EQ(ReadError(R"({"fingers": [{"length": 0.1}, {"length": 0.1, "link": ""}]})"),
            "s.json: fingers[1].link: must not be empty");
  EXPECT_EQ(ReadError(R"({"fingers": {}})"), "s.json: fingers: expected an array, got {}");
  EXPECT_EQ(ReadError(R"({"span": [0.5, 0.1]})"), "s.json: span: lo exceeds hi");
  EXPECT_EQ(ReadError(R"({"extra": {"tail": 9}})"),
            "s.json: extra.tail: value 9 out of range [0, 5]");
  EXPECT_EQ(ReadError(R"({"closed": true, "width": 0.15})"),
            "s.json: width: too wide to be closed");
  EXPECT_EQ(ReadError(R"([1, 2])"), "s.json: (top level): expected an object, got [1,2]");
}

TEST(FieldListTest, ValidateChecksAStructBuiltInCodeWithTheSameWords) {
  auto error = [](const Sample& s) {
    return MessageOf([&] { SampleFields().Validate(s, "sample config"); });
  };
  EXPECT_EQ(error(Sample{}), "(nothing thrown)");
  Sample s;
  s.width = 0.5;
  EXPECT_EQ(error(s), "sample config: width: value 0.5 out of range [0, 0.2]");
  s = Sample{};
  s.fov_deg = 200.0;
  EXPECT_EQ(error(s), "sample config: fov_deg: value 200 out of range [1, 179]");
  s.closed = true;  // fov_deg no longer applies
  EXPECT_EQ(error(s), "(nothing thrown)");
  s = Sample{};
  s.name.clear();
  EXPECT_EQ(error(s), "sample config: name: must not be empty");
  s = Sample{};
  s.target.y() = std::numeric_limits<double>::infinity();  // Range::Any holds every number
  EXPECT_EQ(error(s), "(nothing thrown)");
  s = Sample{};
  s.xy.y() = 11;
  EXPECT_EQ(error(s), "sample config: xy[1]: value 11 out of range [-10, 10]");
  s = Sample{};
  s.colour = static_cast<Colour>(7);
  EXPECT_EQ(error(s), "sample config: colour: a value that is none of \"red\" or \"blue\"");
  s = Sample{};
  s.fingers = {Finger{}, Finger{"x", 0.0}};
  EXPECT_EQ(error(s), "sample config: fingers[1].length: value 0 out of range (0, 0.2]");
  s = Sample{};
  s.inner.count = 0;
  EXPECT_EQ(error(s), "sample config: count: value 0 out of range [1, 10]");
  s = Sample{};
  s.tail = 6;
  EXPECT_EQ(error(s), "sample config: extra.tail: value 6 out of range [0, 5]");
  s = Sample{};
  s.lo = 2;
  EXPECT_EQ(error(s), "sample config: span: lo exceeds hi");
  s = Sample{};
  s.closed = true;
  s.width = 0.15;
  EXPECT_EQ(error(s), "sample config: width: too wide to be closed");
}

TEST(FieldListTest, HooksSeeTheJson) {
  struct Pair {
    double a = 0, b = 0;
  };
  static const FieldList<Pair> list = FieldList<Pair>()
                                          .Number("a", &Pair::a, Range::Any())
                                          .Number("b", &Pair::b, Range::Any())
                                          .AllowKey("note")
                                          .BeforeRead([](const JsonPath& j) {
                                            if (j.Has("a") && j.Has("b"))
                                              j["b"].Fail("give either a or b");
                                          })
                                          .AfterRead([](const JsonPath& j, Pair& p) {
                                            if (!j.Has("b"))
                                              p.b =
                                                  2 * p.a;  // a default that depends on another key
                                          })
                                          .Check([](const Pair& p, const FieldScope& scope) {
                                            if (scope.Given("note") && p.a == 0)
                                              scope.Fail("note", "only with a");
                                          });
  const Json both = Json::parse(R"({"a": 1, "b": 2})");
  EXPECT_EQ(MessageOf([&] { list.Read(JsonPath(both, "p.json", "pair")); }),
            "p.json: pair.b: give either a or b");
  const Json a = Json::parse(R"({"a": 1.5, "note": "x"})");
  EXPECT_DOUBLE_EQ(list.Read(JsonPath(a, "p.json")).b, 3.0);
  const Json note = Json::parse(R"({"note": "x"})");
  EXPECT_EQ(MessageOf([&] { list.Read(JsonPath(note, "p.json")); }), "p.json: note: only with a");
  // ReadFields leaves unknown keys to the caller.
  const Json extra = Json::parse(R"({"a": 1, "other": 0})");
  Pair p;
  list.ReadFields(JsonPath(extra, "p.json"), &p);
  EXPECT_DOUBLE_EQ(p.a, 1.0);
  EXPECT_EQ(MessageOf([&] { list.Read(JsonPath(extra, "p.json")); }),
            "p.json: other: unknown key (allowed: a, b, note)");
}

TEST(FieldListTest, ChecksRunWhereTheyAreListed) {
  struct Two {
    double a = 0, b = 0;
  };
  static const FieldList<Two> list = FieldList<Two>()
                                         .Number("a", &Two::a, Range::Any())
                                         .Check([](const Two& t, const FieldScope& scope) {
                                           if (t.a < 0) scope.Fail("a", "negative");
                                         })
                                         .Number("b", &Two::b, Range::Closed(0.0, 1.0));
  // Both are wrong; the check listed before b fails first, reading and validating alike.
  const Json both = Json::parse(R"({"a": -1, "b": 5})");
  EXPECT_EQ(MessageOf([&] { list.Read(JsonPath(both, "t.json")); }), "t.json: a: negative");
  EXPECT_EQ(MessageOf([&] { list.Validate(Two{-1, 5}, "two"); }), "two: a: negative");
  EXPECT_EQ(MessageOf([&] {
              list.Validate(Two{1, 5}, "two");
            }),
            "two: b: value 5 out of range [0, 1]");
  EXPECT_EQ(list.Keys(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(list.Write(Two{0.5, 0.25}), Json::parse(R"({"a": 0.5, "b": 0.25})"));
}

TEST(RangeTest, OpenAndClosedEnds) {
  EXPECT_TRUE(Range::Closed(0, 1).Contains(0));
  EXPECT_TRUE(Range::Closed(0, 1).Contains(1));
  EXPECT_FALSE(Range::Positive(1).Contains(0));
  EXPECT_TRUE(Range::Positive(1).Contains(1));
  EXPECT_FALSE(Range::Closed(0, 1).Contains(std::nan("")));
  EXPECT_EQ(Range::Positive(100).ToString(), "(0, 100]");
  EXPECT_EQ(Range::Closed(-1, 0.5).ToString(), "[-1, 0.5]");
}

}  // namespace
}  // namespace axisbench::core
