#include "common/errors.hpp"
#include "axisbench/core/json.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"

namespace axisbench::core {
namespace {

using axisbench::testing::MessageOf;

TEST(JsonPathTest, ErrorsNameSourceAndKeyPath) {
  const Json doc = Json::parse(R"({"objects": [{"mass": "heavy", "size": 2.0}], "n": 1.5})");
  const JsonPath root(doc, "task.json");
  EXPECT_EQ(MessageOf([&] { root["objects"][0]["mass"].Number(); }),
            "task.json: objects[0].mass: expected a number, got \"heavy\"");
  EXPECT_NE(MessageOf([&] { root["objects"][0]["size"].Number(0.0, 1.0); })
                .find("objects[0].size: value 2 out of range [0, 1]"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { root["missing"]; }).find("missing: required key is missing"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { root["n"].Int(); }).find("n: expected an integer"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { root.RequireKeys({"objects"}); }).find("n: unknown key"),
            std::string::npos);
  EXPECT_EQ(root["objects"][0].NumberOr("friction", 0.8), 0.8);
}

TEST(JsonFileTest, MalformedFileNamesTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "axisbench_bad.json";
  std::ofstream(path) << "{\"a\": ";
  const std::string msg = MessageOf([&] { ReadJsonFile(path); });
  EXPECT_NE(msg.find(path.string()), std::string::npos);
  EXPECT_NE(msg.find("invalid JSON"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(JsonFileTest, WriteThenReadRoundTrips) {
  const auto path = std::filesystem::temp_directory_path() / "axisbench_rt.json";
  const Json value = {{"a", 1}, {"b", {1.5, 2.5}}};
  WriteJsonFile(path, value);
  EXPECT_EQ(ReadJsonFile(path), value);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace axisbench::core
