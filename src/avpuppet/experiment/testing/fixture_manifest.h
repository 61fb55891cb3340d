// Test-only: a full-factorial manifest.csv with placeholder video files (a few bytes naming the
// stimulus: the server serves them as they are, so tests can tell which was sent).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace avp::experiment::testing {

struct FixtureDesign {
  std::vector<std::string> vowels = {"a", "i"};
  std::vector<std::string> consonants = {"b", "d"};
  std::vector<std::string> items = {"1"};  // item ids are VOWEL CONSONANT VOWEL _ this
  std::vector<std::string> snrs = {""};    // "" for Clear
  std::vector<std::string> modalities = {"HAO", "HAV", "AAO", "AAV"};
};

// Writes `dir`/manifest.csv and `dir`/videos/*.mp4; returns the manifest's path.
std::filesystem::path WriteFixtureManifest(const std::filesystem::path& dir,
                                           const FixtureDesign& design = {});

}  // namespace avp::experiment::testing
