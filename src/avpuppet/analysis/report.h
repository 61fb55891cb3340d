// The analysis report folder: tables as CSV, report.md (Markdown), and SVG figures -
// identification score against SNR per modality with the chance line (as the paper's Figure 8)
// and the confusion matrices as heat maps (as its Table 1).
//
//   report.md                       everything below, in words and tables
//   scores_participants.csv         group, participant, modality, vowel, snr_db, trials, correct,
//                                   timeouts, score (one row per cell)
//   scores_modality.csv, scores_modality_snr.csv, scores_modality_vowel.csv,
//   scores_modality_vowel_snr.csv   mean and SD over participants (scores as proportions)
//   confusion.csv                   modality, vowel, presented, one column per response,
//                                   timeouts, trials, score
//   visual_contribution.csv         snr_db, c_n, c_s, c_a, c_rv, note
//   anova.csv                       per group and effect: SS, df, F, p, partial eta^2, GG
//                                   epsilon with corrected df and p, Mauchly's test; a group
//                                   that was not analysed has one row with the reason in note
//   scores_by_snr.svg, confusion_<modality>.svg
#pragma once

#include <filesystem>
#include <string>

#include "avpuppet/analysis/analysis.h"

namespace avp::analysis {

// Writes the folder `output`, which must not exist or be empty; it is assembled under a
// temporary name beside it and renamed when complete. Throws std::runtime_error otherwise.
void WriteReport(const Analysis& analysis, const std::filesystem::path& output);

// Throws std::runtime_error if `output` exists and is not an empty folder.
void CheckReportFolder(const std::filesystem::path& output);

// A few lines for the terminal: rows read, scores per modality, C_RV, ANOVA refusals.
std::string FormatSummary(const Analysis& analysis);

// The SVG documents, exposed for tests.
std::string ScoreBySnrSvg(const Analysis& analysis);
std::string ConfusionSvg(const Analysis& analysis, Modality modality);

}  // namespace avp::analysis
