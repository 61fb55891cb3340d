// The recordings to make stimuli from: a CSV with columns video, consonant, vowel, item (and
// optionally speaker), one recording per row. `video` is relative to the CSV's folder unless
// absolute. Items must be unique (they name the output files).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace avp::stimuli {

struct Recording {
  std::filesystem::path list;   // the CSV, for messages
  int line = 0;                 // its line in the CSV
  std::filesystem::path video;  // resolved
  std::string consonant, vowel, item, speaker;

  // "list.csv:12" for messages.
  std::string Where() const;
};

// Throws std::runtime_error "<file>:<line>: ..." for a missing column, an empty cell, a label
// the manifest cannot hold (comma, quote), a duplicate item, or no rows.
std::vector<Recording> ReadRecordingList(const std::filesystem::path& csv);

}  // namespace avp::stimuli
