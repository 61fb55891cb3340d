#include "avpuppet/experiment/answers_csv.h"

#include "avpuppet/core/atomic_file.h"

namespace avp::experiment {

std::string AnswersCsv(const std::vector<AnswerRow>& rows) {
  std::string text = std::string(kAnswersHeader) + "\n";
  for (const AnswerRow& r : rows) {
    const Stimulus& s = r.stimulus;
    const bool correct = r.response && *r.response == s.consonant;
    text += r.participant + "," + r.group + "," +
            (r.block == 0 ? std::string("practice") : std::to_string(r.block)) + "," +
            std::to_string(r.trial) + "," + s.vowel + "," + s.consonant + "," + s.item + "," +
            std::string(ModalityName(s.modality)) + "," + SnrCell(s.snr) + "," +
            r.response.value_or("") + "," + (correct ? "1" : "0") + "," +
            (r.rt_ms ? std::to_string(*r.rt_ms) : "") + "," +
            std::string(HeadphoneStatusName(r.headphones)) + "\n";
  }
  return text;
}

void WriteAnswersCsv(const std::filesystem::path& path, const std::vector<AnswerRow>& rows) {
  WriteFileAtomically(path, AnswersCsv(rows));
}

}  // namespace avp::experiment
