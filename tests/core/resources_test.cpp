// The source tree's state as a run records it: a real git repository made by the test, changed
// under results/ (still clean) and elsewhere (modified, named).
#include "axisbench/core/resources.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <unistd.h>

namespace axisbench::core {
namespace {

namespace fs = std::filesystem;

class SourceTreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("axisbench_tree_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "src");
    fs::create_directories(root_ / "results" / "study");
    Write("src/a.cpp", "int a;\n");
    Write("results/study/summary.md", "# one\n");
    Git("init -q");
    Git("add -A");
    Git("-c user.email=t@example.com -c user.name=t commit -q -m init");
  }
  void TearDown() override { fs::remove_all(root_); }

  void Write(const std::string& rel, const std::string& text) {
    std::ofstream(root_ / rel) << text;
  }
  void Git(const std::string& args) {
    const std::string cmd = "git -C '" + root_.string() + "' " + args + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }

  fs::path root_;
};

TEST_F(SourceTreeTest, ChangesUnderResultsLeaveTheTreeClean) {
  SourceTree t = DescribeSourceTree(root_);
  ASSERT_EQ(t.commit.size(), 40u) << t.commit;
  EXPECT_TRUE(t.clean);
  Write("results/study/summary.md", "# two\n");  // a study writing its results
  Write("results/study/new.json", "{}\n");
  t = DescribeSourceTree(root_);
  EXPECT_TRUE(t.clean);
  EXPECT_TRUE(t.modified.empty());
}

TEST_F(SourceTreeTest, ChangesElsewhereAreNamed) {
  Write("src/a.cpp", "int a = 1;\n");
  Write("src/new.cpp", "int b;\n");  // untracked, not ignored: part of what a build may use
  const SourceTree t = DescribeSourceTree(root_);
  EXPECT_FALSE(t.clean);
  EXPECT_EQ(t.modified, (std::vector<std::string>{"src/a.cpp", "src/new.cpp"}));
}

TEST_F(SourceTreeTest, OutsideACheckoutTheCommitIsUnknownAndNotClean) {
  const SourceTree t = DescribeSourceTree(root_ / "src" / "no_such_dir");
  EXPECT_EQ(t.commit, "unknown");
  EXPECT_FALSE(t.clean);
}

}  // namespace
}  // namespace axisbench::core
