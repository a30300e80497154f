#include "axisbench/core/host.hpp"

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "axisbench/core/resources.hpp"

namespace axisbench::core {

bool NativeCpuRequested() {
  const char* v = std::getenv(kNativeCpuEnv);
  return v != nullptr && std::string(v) == "1";
}

Json DescribeHost() {
  // The same list as axisbench.numerics records for training.
  static const char* const kFlags[] = {"avx",         "avx2",        "fma",     "avx512f",
                                       "avx512bw",    "avx512vl",    "avx512_vnni",
                                       "avx512_bf16", "amx_tile"};
  std::string model = "unknown";
  Json flags = Json::array();
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  bool have_model = false, have_flags = false;
  while ((!have_model || !have_flags) && std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (!have_model && line.rfind("model name", 0) == 0) {
      model = value;
      have_model = true;
    } else if (!have_flags && line.rfind("flags", 0) == 0) {
      std::istringstream words(value);
      std::vector<std::string> have;
      for (std::string w; words >> w;) have.push_back(w);
      for (const char* f : kFlags) {
        for (const auto& h : have) {
          if (h == f) {
            flags.push_back(f);
            break;
          }
        }
      }
      have_flags = true;
    }
  }
  return {{"cpu_model", model},
          {"cpu_flags", flags},
          {"logical_cpus", static_cast<int>(std::thread::hardware_concurrency())},
          {"harness_version", Version()}};
}

}  // namespace axisbench::core
