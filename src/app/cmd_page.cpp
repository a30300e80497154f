// `axisbench page`: a Markdown summary (a study's summary.md) as a self-contained HTML page.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "axisbench/io/html.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterPage(CLI::App& app) {
  auto* cmd = app.add_subcommand("page", "a Markdown summary as a self-contained HTML page");
  auto md = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("markdown", *md, "the Markdown file (its images: paths relative to it)")
      ->required();
  cmd->add_option("--out", *out, "the page (default: the Markdown file with .html)");
  cmd->callback([=] {
    const std::filesystem::path html =
        out->empty() ? std::filesystem::path(*md).replace_extension(".html")
                     : std::filesystem::path(*out);
    io::WriteMarkdownPage(*md, html);
    std::printf("page: %s\n", html.c_str());
  });
}

}  // namespace axisbench::app
