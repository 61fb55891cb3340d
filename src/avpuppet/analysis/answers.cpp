#include "avpuppet/analysis/answers.h"

#include <charconv>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include "avpuppet/core/message_text.h"
#include "avpuppet/io/csv_reader.h"
#include "avpuppet/io/text_util.h"

namespace avp::analysis {
namespace {

using io::internal::Quoted;

std::optional<long long> WholeNumber(std::string_view s) {
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

}  // namespace

AnswerSet ReadAnswers(const std::filesystem::path& path) {
  return WithFileErrors(path, [&] {
    io::CsvReader csv(path);
    const std::size_t c_participant = csv.Column("participant"), c_group = csv.Column("group"),
                      c_block = csv.Column("block"), c_trial = csv.Column("trial"),
                      c_vowel = csv.Column("vowel"), c_consonant = csv.Column("consonant"),
                      c_item = csv.Column("item"), c_modality = csv.Column("modality"),
                      c_snr = csv.Column("snr_db"), c_response = csv.Column("response"),
                      c_correct = csv.Column("correct"), c_rt = csv.Column("rt_ms");
    AnswerSet set;
    set.path = path;
    std::map<std::string, std::pair<std::string, std::size_t>> group_of;  // participant -> group
    std::map<std::tuple<std::string, int, int>, std::size_t> seen;        // -> line
    while (csv.Next()) {
      Answer a;
      a.line = csv.line();
      const auto required = [&](std::size_t column, std::string& out) {
        if (csv.Empty(column))
          throw csv.Error("empty " + std::string(csv.header()[column]) + " (it is required)");
        out = std::string(csv.Cell(column));
      };
      required(c_participant, a.participant);
      required(c_group, a.group);
      required(c_vowel, a.vowel);
      required(c_consonant, a.consonant);
      a.item = std::string(csv.Cell(c_item));
      const std::string_view modality = csv.Cell(c_modality);
      if (const auto m = ParseModality(modality)) {
        a.modality = *m;
      } else {
        throw csv.Error("unknown modality " + Quoted(modality) + " (expected " +
                        std::string(kModalityChoices) + ")");
      }
      const std::string_view block = csv.Cell(c_block);
      const bool practice = block == "practice";
      if (!practice) {
        const auto b = WholeNumber(block);
        if (!b || *b < 1 || *b > 1000000)
          throw csv.Error("bad block " + Quoted(block) + " (expected 'practice' or 1, 2, ...)");
        a.block = static_cast<int>(*b);
      }
      const auto trial = WholeNumber(csv.Cell(c_trial));
      if (!trial || *trial < 1 || *trial > 1000000)
        throw csv.Error("bad trial " + Quoted(csv.Cell(c_trial)) + " (expected 1, 2, ...)");
      a.trial = static_cast<int>(*trial);
      if (!csv.Empty(c_snr)) a.snr = Snr(csv.Number(c_snr));
      a.response = std::string(csv.Cell(c_response));
      const std::string_view correct = csv.Cell(c_correct);
      if (correct != "0" && correct != "1")
        throw csv.Error("bad correct " + Quoted(correct) + " (expected 0 or 1)");
      a.correct = correct == "1";
      if (a.timed_out()) {
        if (a.correct) throw csv.Error("correct is 1 for a time-out (empty response)");
        if (!csv.Empty(c_rt))
          throw csv.Error("rt_ms " + Quoted(csv.Cell(c_rt)) +
                          " for a time-out (empty response); it must be empty");
      } else {
        if (a.correct != (a.response == a.consonant))
          throw csv.Error("correct is " + std::string(correct) + " but the response " +
                          Quoted(a.response) + (a.correct ? " is not " : " is ") +
                          "the consonant presented " + Quoted(a.consonant));
        const std::string_view rt = csv.Cell(c_rt);
        const auto ms = WholeNumber(rt);
        if (rt.empty()) throw csv.Error("empty rt_ms for an answer (only time-outs have none)");
        if (!ms || *ms < 0 || *ms > 100000000)
          throw csv.Error("bad rt_ms " + Quoted(rt) + " (expected whole milliseconds, >= 0)");
        a.rt_ms = static_cast<int>(*ms);
      }
      const auto [it, fresh] = group_of.try_emplace(a.participant, a.group, a.line);
      if (!fresh && it->second.first != a.group)
        throw csv.Error("participant " + Quoted(a.participant) + " in group " + Quoted(a.group) +
                        " but in group " + Quoted(it->second.first) + " on line " +
                        std::to_string(it->second.second));
      if (practice) {
        ++set.practice_rows;
        continue;
      }
      const auto [trial_it, new_trial] =
          seen.try_emplace({a.participant, a.block, a.trial}, a.line);
      if (!new_trial)
        throw csv.Error("participant " + Quoted(a.participant) + " block " +
                        std::to_string(a.block) + " trial " + std::to_string(a.trial) +
                        " again (first on line " + std::to_string(trial_it->second) + ")");
      set.timeouts += a.timed_out();
      set.answers.push_back(std::move(a));
    }
    if (set.answers.empty())
      throw std::runtime_error(path.string() + ": no test rows (" +
                               std::to_string(set.practice_rows) + " practice rows)");
    std::set<std::string> consonants;
    for (const Answer& a : set.answers) consonants.insert(a.consonant);
    set.consonants.assign(consonants.begin(), consonants.end());
    for (const Answer& a : set.answers)
      if (!a.timed_out() && !consonants.count(a.response)) {
        std::string list;
        for (const std::string& c : set.consonants) list += (list.empty() ? "" : ", ") + c;
        throw std::runtime_error(path.string() + ":" + std::to_string(a.line) + ": response " +
                                 Quoted(a.response) + " is none of the consonants presented (" +
                                 list + ")");
      }
    return set;
  });
}

}  // namespace avp::analysis
