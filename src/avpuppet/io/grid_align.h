// GRID corpus word alignments (.align): one "start end word" line per word, times in units of
// 1/25000 s; "sil" and "sp" mark silence.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace avp::io {

struct AlignedWord {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string word;
};

// Throws std::runtime_error naming the file and line for a malformed line, times that run
// backwards, or an empty file.
std::vector<AlignedWord> ReadGridAlign(const std::filesystem::path& path);

}  // namespace avp::io
