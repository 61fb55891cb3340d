// Do the lips close where the words say they must? On clips with word alignments (GRID), the
// share of bilabial words (bin, blue, by, place, please, letters b, p, m) in which the lips
// close, and the share of other words with a closure they should not have - measured from the
// articulatory model's parameters and, for comparison, from the raw landmarks.
//
// Closure: the inner-lip opening (mean of y(67)-y(61), y(66)-y(62), y(65)-y(63) in the head
// frame, percent of the outer eye corner distance) falls below a per-speaker threshold. From
// the model it is the opening of the shape the parameters reconstruct (a linear function of
// them, ArticulatoryModel::InnerLipOpeningGradient); raw, the opening of the observed points
// after rigid-motion removal. The threshold is calibrated per speaker without labels: the
// speaker's closed level (2nd percentile of the opening over all frames) plus a fixed fraction
// of the speaker's range (98th minus 2nd percentile).
//
// Windows: a bilabial word is searched from one frame before its acoustic start (the closure of
// a word-initial stop is silent and precedes the burst that starts the word), other words in
// their interior, one frame in from each end (so a neighbour's closure or the rest position in
// silence is not counted against them). Labiodental words (f, v, four, five, seven: the lower
// lip against the upper teeth, which looks much like a closure) are reported on their own.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/core/types.h"
#include "avpuppet/io/grid_align.h"

namespace avp::eval {

enum class LabialClass { kSilence, kBilabial, kLabiodental, kOther };
LabialClass ClassifyGridWord(std::string_view word);

struct AlignedClip {
  std::string name;
  std::vector<io::AlignedWord> words;
  std::vector<TrackRecord> track;
};

struct ClosureOptions {
  double range_fraction = 0.25;  // threshold = closed level + this * range
  double closed_quantile = 0.02;
  double open_quantile = 0.98;
  int bilabial_lead_frames = 1;
  int other_margin_frames = 1;
};

struct ClosureScore {
  double threshold = 0.0;  // head units (% outer eye corner distance)
  double closed_level = 0.0, open_level = 0.0;
  int bilabial_words = 0, bilabial_closed = 0;
  int other_words = 0, other_closed = 0;
  int labiodental_words = 0, labiodental_closed = 0;
  // Threshold-free: the probability that a bilabial word's smallest opening is below an other
  // word's (area under the ROC curve).
  double auc = 0.0;
  std::map<std::string, std::pair<int, int>> other_by_word;  // word -> (closed, total)

  double HitRate() const { return bilabial_words ? double(bilabial_closed) / bilabial_words : 0; }
  double FalseRate() const { return other_words ? double(other_closed) / other_words : 0; }
};

struct ClosureReport {
  ClosureScore model;
  ClosureScore raw;
  int clips = 0;
  int frames = 0;         // frames with a face
  int words_skipped = 0;  // words whose window held no tracked frame
};

// The times [from, to) in which a word's closure is searched (the windows above), for a track
// sampled every `frame_s` seconds; `kind` is not kSilence.
struct SearchWindow {
  double from_s = 0.0, to_s = 0.0;
};
SearchWindow WordSearchWindow(const io::AlignedWord& word, LabialClass kind, double frame_s,
                              const ClosureOptions& options = {});

// Throws std::invalid_argument when no clip has a tracked frame.
ClosureReport EvaluateClosures(const articulatory::ArticulatoryModel& model,
                               const std::vector<AlignedClip>& clips,
                               const ClosureOptions& options = {});

std::string FormatClosureReport(const ClosureReport& report);

}  // namespace avp::eval
