// The answers of an identification experiment (`answers.csv`, written by `avpuppet experiment
// export` or any other tool in the same format) as typed, validated rows.
//
// Columns (any order, extra columns ignored): participant, group, block, trial, vowel,
// consonant, item, modality, snr_db, response, correct, rt_ms. `block` is `practice` or the
// block's number; `snr_db` is empty for Clear; `response` is empty for a time-out, which then
// has correct = 0 and no rt_ms. Every rule broken names its file and line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/conditions.h"

namespace avp::analysis {

struct Answer {
  std::size_t line = 0;  // in the file, 1-based
  std::string participant;
  std::string group;
  int block = 0;  // 1, 2, ... (practice rows are not kept)
  int trial = 0;
  std::string vowel;
  std::string consonant;  // presented
  std::string item;
  Modality modality = Modality::kHAO;
  Snr snr;
  std::string response;  // empty: time-out
  bool correct = false;
  std::optional<int> rt_ms;

  bool timed_out() const { return response.empty(); }
};

struct AnswerSet {
  std::filesystem::path path;
  std::vector<Answer> answers;  // test rows only, in file order
  int practice_rows = 0;        // read, checked and left out
  int timeouts = 0;             // among `answers`
  // The response alternatives: every consonant presented, sorted. Responses must be among
  // them; chance is 1 / their number.
  std::vector<std::string> consonants;
};

// Reads and checks answers.csv. Throws std::runtime_error "<file>:<line>: <reason>" for the
// first malformed row: a missing column, an empty participant/group/vowel/consonant, an unknown
// modality, a block that is neither `practice` nor a positive integer, a trial that is not a
// positive integer, an snr_db that is not a number, correct not 0/1 or not equal to
// response == consonant, an rt_ms that is negative or not an integer (or missing for an answer,
// or present for a time-out), a response that is no presented consonant, a participant in two
// groups, or the same participant/block/trial twice. Also throws for a file without test rows.
AnswerSet ReadAnswers(const std::filesystem::path& path);

}  // namespace avp::analysis
