#pragma once
// The one resource finder: robots/, tasks/, scripts/ are found through the environment
// variable AXISBENCH_ROOT, then the source tree this build came from.

#include <filesystem>
#include <string>
#include <vector>

namespace axisbench::core {

// The resource root directory.
std::filesystem::path ResourceRoot();

// `path` as given if it exists (absolute or relative to the working directory), otherwise
// ResourceRoot()/path. Throws InputError naming the path if neither exists.
std::filesystem::path ResolveResource(const std::filesystem::path& path);

// `path` as a record that travels: relative to ResourceRoot() where it lies under it (generic
// form, e.g. "tasks/stages/pick_up_bowl.json"), else as given.
std::string PortablePath(const std::filesystem::path& path);

// The harness version string (CMake project version).
std::string Version();

// The state of the source tree this build came from (AXISBENCH_SOURCE_ROOT, not the run's
// resource root): its git commit and whether anything outside `results/` differs from it.
// Changes under results/ do not count: studies write their results there while they run.
struct SourceTree {
  std::string commit = "unknown";      // HEAD; "unknown" outside a git checkout
  bool clean = false;                  // no change outside results/ (false when unknown)
  std::vector<std::string> modified;   // the changed paths outside results/ (tracked files
                                       // changed, and untracked files not ignored), at most 20
};
SourceTree DescribeSourceTree();
// The same for the git checkout at `root` (a test's repository).
SourceTree DescribeSourceTree(const std::filesystem::path& root);

// DescribeSourceTree()'s commit, "-dirty" appended unless the tree is clean.
std::string SourceCommit();

}  // namespace axisbench::core
