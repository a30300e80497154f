// Bad suite files are refused with the file, key and value named.
#include "axisbench/suite/spec.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "axisbench/suite/manifest.hpp"
#include "common/errors.hpp"
#include "suite/suite_fixture.hpp"

namespace axisbench::suite {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::MessageOf;

TEST_F(SuiteTest, BadSuiteFilesAreNamed) {
  Json spec = SmallSuite();
  spec["axes"]["lighting"] = {{"tasks", {"pick_up_bowl"}}, {"episodes", 1}};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { LoadSuiteSpec(file_); }).find("axes.lighting: unknown axis"),
            std::string::npos);
  spec = SmallSuite();
  spec["axes"]["nominal"]["tasks"] = {"pick_up_teapot"};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { LoadSuiteSpec(file_); }).find("unknown task \"pick_up_teapot\""),
            std::string::npos);
  spec = SmallSuite();
  spec["protocol"]["image_size"] = {128, 128};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { FreezeSuite(LoadSuiteSpec(file_)); }).find("image_size"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "small.episodes.jsonl"));
  EXPECT_NE(MessageOf([&] { LoadFrozenSuite(dir_ / "missing.json"); }).find("no such suite file"),
            std::string::npos);
}

}  // namespace
}  // namespace axisbench::suite
