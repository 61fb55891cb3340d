#include "avpuppet/cli/output_guard.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "avpuppet/io/table_sidecar.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

struct Named {
  std::string flag;  // as the user knows it: "--output", "--params-out", "input"
  std::string path;
};

std::string FlagOf(const CLI::Option& option) {
  if (option.get_positional()) return option.get_name(true, false);
  const std::vector<std::string>& longs = option.get_lnames();
  return longs.empty() ? option.get_name() : "--" + longs.front();
}

bool IsOutput(const CLI::Option& option) {
  return std::any_of(kOutputOptions.begin(), kOutputOptions.end(),
                     [&](std::string_view name) { return option.check_lname(std::string(name)); });
}

bool IsTable(const std::string& path) {
  std::string extension = fs::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".csv";
}

fs::path Resolved(const std::string& path) {
  std::error_code error;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, error), error);
  return error ? fs::path(path).lexically_normal() : p;
}

}  // namespace

std::string OutputOverInput(const CLI::App& command) {
  std::vector<Named> outputs, inputs;
  for (const CLI::Option* option : command.get_options()) {
    if (option->count() == 0) continue;
    for (const std::string& value : option->results()) {
      if (value.empty()) continue;
      if (IsOutput(*option)) {
        outputs.push_back({FlagOf(*option), value});
        // A table's sidecar is written beside it (io/table_sidecar.h): an output too.
        if (IsTable(value))
          outputs.push_back({FlagOf(*option) + "'s sidecar", io::SidecarPath(value).string()});
      } else {
        std::error_code error;
        if (fs::is_regular_file(value, error)) inputs.push_back({FlagOf(*option), value});
      }
    }
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Named& out = outputs[i];
    for (const Named& in : inputs) {
      std::error_code error;
      if (fs::exists(out.path, error) && fs::equivalent(out.path, in.path, error) && !error)
        return out.flag + " " + out.path + " is the input " + in.path + " (" + in.flag +
               "): writing it would destroy the input; choose another output";
    }
    for (std::size_t j = 0; j < i; ++j)
      if (Resolved(outputs[j].path) == Resolved(out.path))
        return outputs[j].flag + " and " + out.flag + " both name " + out.path +
               ": one output would overwrite the other";
  }
  for (const CLI::App* sub : command.get_subcommands())
    if (std::string error = OutputOverInput(*sub); !error.empty()) return error;
  return "";
}

}  // namespace avp::cli
