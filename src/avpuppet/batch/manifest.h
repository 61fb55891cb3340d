// The corpus a batch runs over (avpuppet batch MANIFEST.csv): one recording per row.
//
// Columns: `path` (a video; relative to the manifest's folder unless absolute) and `speaker`
// (whose articulatory model the recording shares), an optional `name` (the outputs' file name;
// by default the video's file name without its extension), and any other columns, which are
// labels kept through to the outputs (the state database and summary.csv).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace avp::batch {

struct Recording {
  int line = 0;                // in the manifest
  std::filesystem::path path;  // resolved
  std::string speaker;
  std::string name;  // unique in the manifest; names the outputs
  std::vector<std::pair<std::string, std::string>> labels;  // the other columns, in order
};

struct Manifest {
  std::filesystem::path file;
  std::vector<std::string> label_columns;
  std::vector<Recording> recordings;  // in the file's order
};

// Reads and checks the whole manifest before any work: a missing `path` or `speaker` column, an
// empty cell, a video that is not there, a name that cannot name a file or appears twice. Throws
// std::runtime_error with every bad row ("manifest.csv:12: ...", one per line, at most 20 listed,
// then how many more), or one line for a file that cannot be read or has no rows.
Manifest ReadManifest(const std::filesystem::path& csv);

// `speaker` as a file name: letters, digits, '_', '-' and '.' kept, anything else '_'.
std::string FileNameOf(const std::string& speaker);

}  // namespace avp::batch
