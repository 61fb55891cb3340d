// answers.csv, the experiment's export and `avpuppet analyze`'s input: one row per answer,
// columns participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,
// rt_ms,headphones. block is "practice" or the block's number in the session; response and
// rt_ms are empty for a time-out (correct 0); snr_db empty for Clear; headphones is the
// participant's screening (passed, failed or untested: the rule was off).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avpuppet/experiment/experiment_db.h"

namespace avp::experiment {

inline constexpr const char* kAnswersHeader =
    "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,rt_ms,"
    "headphones";

// The whole file's text, header first.
std::string AnswersCsv(const std::vector<AnswerRow>& rows);
// Writes AnswersCsv(rows) atomically (core/atomic_file.h).
void WriteAnswersCsv(const std::filesystem::path& path, const std::vector<AnswerRow>& rows);

}  // namespace avp::experiment
