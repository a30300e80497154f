#include "axisbench/core/resources.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "axisbench/core/error.hpp"

namespace axisbench::core {

std::filesystem::path ResourceRoot() {
  if (const char* env = std::getenv("AXISBENCH_ROOT"); env != nullptr && *env != '\0') {
    return env;
  }
  return AXISBENCH_SOURCE_ROOT;
}

std::filesystem::path ResolveResource(const std::filesystem::path& path) {
  if (std::filesystem::exists(path)) return path;
  if (path.is_relative()) {
    const auto in_root = ResourceRoot() / path;
    if (std::filesystem::exists(in_root)) return in_root;
  }
  throw InputError(path.string() + ": file not found (also looked under " +
                   ResourceRoot().string() + ")");
}

std::string PortablePath(const std::filesystem::path& path) {
  std::error_code ec;
  const auto abs = std::filesystem::weakly_canonical(std::filesystem::absolute(path), ec);
  const auto root = std::filesystem::weakly_canonical(ResourceRoot(), ec);
  if (!ec) {
    const auto rel = abs.lexically_relative(root);
    if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  }
  return path.generic_string();
}

std::string Version() { return AXISBENCH_VERSION; }

namespace {
// The first line a shell command prints ("" if it fails).
std::string FirstLine(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return "";
  char buffer[256] = {0};
  if (std::fgets(buffer, sizeof buffer, pipe.get()) == nullptr) return "";
  std::string line(buffer);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}
}  // namespace

namespace {
// Every line a shell command prints (none if it fails).
std::vector<std::string> Lines(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  std::vector<std::string> lines;
  if (!pipe) return lines;
  std::string line;
  for (int c; (c = std::fgetc(pipe.get())) != EOF;) {
    if (c != '\n') {
      line.push_back(static_cast<char>(c));
      continue;
    }
    lines.push_back(std::move(line));
    line.clear();
  }
  if (!line.empty()) lines.push_back(std::move(line));
  return lines;
}
}  // namespace

SourceTree DescribeSourceTree() { return DescribeSourceTree(AXISBENCH_SOURCE_ROOT); }

SourceTree DescribeSourceTree(const std::filesystem::path& root) {
  constexpr size_t kMaxListed = 20;
  const std::string git = "git -C '" + root.string() + "' ";
  SourceTree tree;
  const std::string commit = FirstLine(git + "rev-parse HEAD 2>/dev/null");
  if (commit.empty()) return tree;
  tree.commit = commit;
  tree.clean = true;
  // Porcelain v1: "XY path" or "XY from -> to"; paths relative to the top of the tree.
  for (const auto& line : Lines(git + "status --porcelain=v1 2>/dev/null")) {
    if (line.size() < 4) continue;
    std::string path = line.substr(3);
    if (const auto arrow = path.find(" -> "); arrow != std::string::npos) {
      path = path.substr(arrow + 4);
    }
    if (path.rfind("results/", 0) == 0 || path.rfind("\"results/", 0) == 0) continue;
    tree.clean = false;
    if (tree.modified.size() < kMaxListed) tree.modified.push_back(path);
  }
  return tree;
}

std::string SourceCommit() {
  const SourceTree tree = DescribeSourceTree();
  if (tree.commit == "unknown") return tree.commit;
  return tree.commit + (tree.clean ? "" : "-dirty");
}

}  // namespace axisbench::core
