// The recordings to make stimuli from: a CSV with columns video, consonant, vowel, item (and
// optionally speaker), one recording per row. `video` is relative to the CSV's folder unless
// absolute. Items must be unique (they name the output files).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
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

// A noise condition: nullopt = Clear (no noise), else the SNR in dB.
using Snr = std::optional<double>;
// "clear,-6,-12,-18" -> {Clear, -6, -12, -18}. Throws std::invalid_argument naming the bad entry.
std::vector<Snr> ParseSnrList(std::string_view text);
// "clear", "-6", "-12.5": the condition's name in seeds and the manifest's snr_db text ("" for
// Clear there).
std::string SnrName(const Snr& snr);

}  // namespace avp::stimuli
