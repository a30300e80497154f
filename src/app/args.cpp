// Argument helpers shared by the subcommands.
#include <cstdlib>
#include <string>
#include <vector>

#include "axisbench/core/error.hpp"
#include "commands.hpp"

namespace axisbench::app {

std::vector<double> ParseNumberList(const std::string& text, const std::string& option) {
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size()) {
      throw InputError(option + ": '" + item + "' is not a number (in '" + text + "')");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace axisbench::app
