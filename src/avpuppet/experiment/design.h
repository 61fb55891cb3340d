// The identification experiment's design (paper section 4.1.3), as pure functions of the
// manifest, the options and a seed, so a participant's whole session is reproducible from the
// seed recorded in the database.
//
// A session: a practice block of `practice` stimuli drawn from the group's stimuli, then one
// block per vowel context in a random order. A block holds every stimulus of that vowel in the
// group's modalities (all noise levels, consonants and items) `repetitions` times, shuffled:
// paper: 4 SNRs x 2 modalities x 5 consonants x 2 items x 2 repetitions = 160 trials.
// Between-subjects groups: a new participant joins the group with the fewest participants,
// ties broken by a draw from the participant's seed.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/experiment/manifest.h"

namespace avp::experiment {

struct Group {
  std::string name;                  // e.g. human
  std::vector<Modality> modalities;  // e.g. HAO, HAV
  bool operator==(const Group&) const = default;
};

// The paper's groups: human (HAO, HAV) and avatar (AAO, AAV).
std::vector<Group> DefaultGroups();
// "human=HAO,HAV" -> {human, {HAO, HAV}}. Throws std::invalid_argument on a bad spec.
Group ParseGroup(const std::string& spec);

// What a failed headphone screening (headphone_screen.h) does to a participant's session.
enum class HeadphoneRule {
  kOff,   // no screening
  kFlag,  // screened; a failure is recorded (answers.csv's headphones column), the session goes on
  kExclude,  // screened; a failure ends the session before the practice block
};
std::string_view HeadphoneRuleName(HeadphoneRule rule);  // "off", "flag", "exclude"
std::optional<HeadphoneRule> ParseHeadphoneRule(std::string_view name);

struct DesignOptions {
  std::vector<Group> groups = DefaultGroups();
  int repetitions = 2;       // presentations of each stimulus per block
  int practice = 3;          // trials in the practice block (0: none)
  int time_limit_ms = 4000;  // response limit, counted from the stimulus's onset
  // Off here, so a design made in code runs no screening; `experiment serve` defaults to flag.
  HeadphoneRule headphone_check = HeadphoneRule::kOff;

  // Empty if usable with `manifest`, else why not (e.g. a group with no stimuli).
  std::string Check(const Manifest& manifest) const;
  bool operator==(const DesignOptions&) const = default;
};

// SplitMix64 (Steele et al. 2014): fully specified, so shuffles are the same with every
// standard library (std::shuffle and the std distributions are not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  // Uniform in [0, n), n > 0, without modulo bias.
  std::uint64_t Below(std::uint64_t n);
  template <typename T>
  void Shuffle(std::vector<T>& v) {  // Fisher-Yates
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Below(i)]);
  }

 private:
  std::uint64_t state_;
};

// The index into DesignOptions::groups of a new participant's group: the one with the fewest
// participants (`counts`, one per group); among equals, a draw from `seed`.
std::size_t AssignGroup(const std::vector<int>& counts, std::uint64_t seed);

struct PlannedTrial {
  int block = 0;            // 0: practice; else 1, 2, ... in session order
  std::string block_vowel;  // the block's vowel context ("" for practice)
  int trial = 0;            // 1-based within the block
  int stimulus = 0;         // index into the manifest's stimuli
};

// The whole session of a participant of `group`, in presentation order.
std::vector<PlannedTrial> PlanSession(const std::vector<Stimulus>& stimuli, const Group& group,
                                      const DesignOptions& options, std::uint64_t seed);

}  // namespace avp::experiment
