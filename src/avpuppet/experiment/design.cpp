#include "avpuppet/experiment/design.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

namespace avp::experiment {

std::vector<Group> DefaultGroups() {
  return {{"human", {Modality::kHAO, Modality::kHAV}},
          {"avatar", {Modality::kAAO, Modality::kAAV}}};
}

Group ParseGroup(const std::string& spec) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw std::invalid_argument("group must be NAME=MODALITY,... (e.g. human=HAO,HAV), not '" +
                                spec + "'");
  Group group{spec.substr(0, eq), {}};
  for (char c : group.name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      throw std::invalid_argument("group name '" + group.name + "': letters, digits, _ and - only");
  std::size_t start = eq + 1;
  while (start <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string name = spec.substr(start, comma - start);
    const std::optional<Modality> modality = ParseModality(name);
    if (!modality)
      throw std::invalid_argument("group '" + group.name + "': modality must be " +
                                  std::string(kModalityChoices) + ", not '" + name + "'");
    if (std::find(group.modalities.begin(), group.modalities.end(), *modality) !=
        group.modalities.end())
      throw std::invalid_argument("group '" + group.name + "': " + name + " twice");
    group.modalities.push_back(*modality);
    start = comma + 1;
  }
  return group;
}

std::string_view HeadphoneRuleName(HeadphoneRule rule) {
  switch (rule) {
    case HeadphoneRule::kOff:
      return "off";
    case HeadphoneRule::kFlag:
      return "flag";
    case HeadphoneRule::kExclude:
      return "exclude";
  }
  return "off";
}

std::optional<HeadphoneRule> ParseHeadphoneRule(std::string_view name) {
  for (const HeadphoneRule rule :
       {HeadphoneRule::kOff, HeadphoneRule::kFlag, HeadphoneRule::kExclude})
    if (HeadphoneRuleName(rule) == name) return rule;
  return std::nullopt;
}

std::string DesignOptions::Check(const Manifest& manifest) const {
  if (groups.empty()) return "no groups";
  std::set<std::string> names;
  for (const Group& g : groups) {
    if (!names.insert(g.name).second) return "group '" + g.name + "' twice";
    if (g.modalities.empty()) return "group '" + g.name + "' has no modality";
    for (const Modality m : g.modalities) {
      const bool present = std::any_of(manifest.stimuli.begin(), manifest.stimuli.end(),
                                       [&](const Stimulus& s) { return s.modality == m; });
      if (!present)
        return "group '" + g.name + "': the manifest has no " + std::string(ModalityName(m)) +
               " stimulus";
    }
  }
  if (repetitions < 1 || repetitions > 100)
    return "repetitions must be in 1..100, not " + std::to_string(repetitions);
  if (practice < 0 || practice > 100)
    return "practice must be in 0..100, not " + std::to_string(practice);
  if (time_limit_ms < 500 || time_limit_ms > 600000)
    return "time limit must be 0.5..600 s, not " + std::to_string(time_limit_ms) + " ms";
  return "";
}

std::uint64_t Random::Next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Random::Below(std::uint64_t n) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x = Next();
  while (x >= limit) x = Next();
  return x % n;
}

std::size_t AssignGroup(const std::vector<int>& counts, std::uint64_t seed) {
  if (counts.empty()) throw std::invalid_argument("AssignGroup: no groups");
  const int fewest = *std::min_element(counts.begin(), counts.end());
  std::vector<std::size_t> tied;
  for (std::size_t g = 0; g < counts.size(); ++g)
    if (counts[g] == fewest) tied.push_back(g);
  // A stream of its own, so the draw does not shift the session's shuffles.
  Random random(seed ^ 0x67726f7570ULL);
  return tied[random.Below(tied.size())];
}

std::vector<PlannedTrial> PlanSession(const std::vector<Stimulus>& stimuli, const Group& group,
                                      const DesignOptions& options, std::uint64_t seed) {
  Random random(seed);
  const auto in_group = [&](const Stimulus& s) {
    return std::find(group.modalities.begin(), group.modalities.end(), s.modality) !=
           group.modalities.end();
  };
  std::vector<PlannedTrial> session;

  std::vector<int> pool;
  for (std::size_t i = 0; i < stimuli.size(); ++i)
    if (in_group(stimuli[i])) pool.push_back(static_cast<int>(i));
  if (pool.empty()) throw std::invalid_argument("group '" + group.name + "' has no stimuli");
  random.Shuffle(pool);
  for (int t = 0; t < options.practice; ++t)  // more practice trials than stimuli: cycle
    session.push_back({0, "", t + 1, pool[static_cast<std::size_t>(t) % pool.size()]});

  std::vector<std::string> vowels = VowelsOf(stimuli);
  random.Shuffle(vowels);
  int block = 0;
  for (const std::string& vowel : vowels) {
    std::vector<int> trials;
    for (std::size_t i = 0; i < stimuli.size(); ++i)
      if (stimuli[i].vowel == vowel && in_group(stimuli[i]))
        for (int r = 0; r < options.repetitions; ++r) trials.push_back(static_cast<int>(i));
    if (trials.empty()) continue;  // this group has no stimulus in that vowel context
    random.Shuffle(trials);
    ++block;
    for (std::size_t t = 0; t < trials.size(); ++t)
      session.push_back({block, vowel, static_cast<int>(t) + 1, trials[t]});
  }
  return session;
}

}  // namespace avp::experiment
