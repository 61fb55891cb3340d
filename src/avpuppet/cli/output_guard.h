// No output over an input. A command whose output names one of its own inputs would destroy the
// input (`track in.mp4 -o in.mp4`, `render p.csv -o p.csv`, `puppet in.mp4 --params-out
// in.mp4`), and two outputs naming one file would lose one of them (`-o x --params-out x`). Both
// are refused before any work, for every command, from its parsed flags: the output options
// (kOutputOptions) against every other option's and positional's value that names an existing
// regular file, compared as files (the same file through another path, a symbolic or a hard
// link), and the outputs against each other by their resolved paths. A CSV output's sidecar
// ("out.csv" -> "out.csv.json", io/table_sidecar.h) counts as an output of its own.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace avp::cli {

// The long names (without dashes) of the options that name files or folders a command writes.
inline constexpr std::array<std::string_view, 10> kOutputOptions = {
    "output", "params-out", "overlay",     "save-model", "sheet",
    "ced",    "arkit-csv",  "arkit-jsonl", "csv",        "record"};

// Empty when `command` (parsed) and the subcommands it parsed write no output over an input or
// another output; else a one-line error naming both.
std::string OutputOverInput(const CLI::App& command);

}  // namespace avp::cli
