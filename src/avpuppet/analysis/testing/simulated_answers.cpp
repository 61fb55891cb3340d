#include "avpuppet/analysis/testing/simulated_answers.h"

#include <cmath>
#include <stdexcept>

#include "avpuppet/experiment/design.h"

namespace avp::analysis::testing {
namespace {

double Uniform(experiment::Random& random) {  // [0, 1), 53 bits
  return double(random.Next() >> 11) * 0x1.0p-53;
}

}  // namespace

std::vector<std::string> SimulatedParticipants(const SimulatedExperiment& e) {
  std::vector<std::string> out;
  for (const char* prefix : {"h", "a"})
    for (int i = 1; i <= e.participants_per_group; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

double SimulatedThreshold(const SimulatedExperiment& e, const std::string& participant,
                          Modality modality) {
  const int i = std::stoi(participant.substr(1)) - 1;
  const int n = e.participants_per_group;
  const double shift = n > 1 ? e.participant_spread_db * (2.0 * i / (n - 1) - 1) : 0.0;
  return e.threshold_db[static_cast<int>(modality)] + shift;
}

std::string SimulatedAnswersCsv(const SimulatedExperiment& e) {
  experiment::Random random(e.seed);
  std::string csv =
      "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,"
      "rt_ms\n";
  std::vector<Snr> snrs;
  if (e.clear) snrs.push_back(Snr());
  for (double db : e.snrs_db) snrs.push_back(Snr(db));
  for (const std::string& who : SimulatedParticipants(e)) {
    const bool human = who[0] == 'h';
    const std::string group = human ? "human" : "avatar";
    csv += who + "," + group + ",practice,1," + e.vowels[0] + "," + e.consonants[0] + ",p," +
           (human ? "HAV" : "AAV") + ",," + e.consonants[0] + ",1,900\n";
    int trial = 0;
    for (const std::string& vowel : e.vowels)
      for (Modality m : human ? std::array{Modality::kHAO, Modality::kHAV}
                              : std::array{Modality::kAAO, Modality::kAAV})
        for (const Snr& snr : snrs)
          for (std::size_t c = 0; c < e.consonants.size(); ++c)
            for (int rep = 0; rep < e.repetitions; ++rep) {
              const double f =
                  snr ? 1 / (1 + std::exp(-e.slope_per_db * (*snr - SimulatedThreshold(e, who, m))))
                      : 1.0;
              const std::size_t response = Uniform(random) < (1 - e.lapse) * f
                                               ? c
                                               : std::size_t(random.Below(e.consonants.size()));
              const std::string item =
                  e.consonants[c] + "_" + vowel + "_" + std::to_string(rep % e.speakers + 1);
              csv += who + "," + group + ",1," + std::to_string(++trial) + "," + vowel + "," +
                     e.consonants[c] + "," + item + "," + std::string(ModalityName(m)) + "," +
                     SnrCell(snr) + "," + e.consonants[response] + "," +
                     (response == c ? "1" : "0") + ",800\n";
            }
  }
  return csv;
}

}  // namespace avp::analysis::testing
