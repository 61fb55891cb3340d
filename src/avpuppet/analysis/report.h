// The analysis report folder: tables as CSV, report.md (Markdown), and SVG figures -
// identification score against SNR per modality with the chance line (as the paper's Figure 8),
// the confusion matrices as heat maps (as its Table 1) and the psychometric fits.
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
//   psychometric.csv                per participant and modality: the logistic fit's SRT, slope,
//                                   lapse, their SEs and intervals, whether usable and why not
//   av_benefit.csv                  per participant and face: SRT(AO) - SRT(AV) dB, SE, interval
//   av_benefit_summary.csv          per face: mean benefit over participants, SD, t interval
//   glmm_fixed.csv, glmm_random.csv (with --glmm) the mixed model's fixed effects (estimate, SE,
//                                   z, p, odds ratio and interval) and variance components;
//   glmm_trials.csv, glmm.R         the trials it was fitted on and the script that fitted them
//   scores_by_snr.svg, confusion_<modality>.svg, psychometric.svg (fits over the data points)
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
std::string PsychometricSvg(const Analysis& analysis);

}  // namespace avp::analysis
