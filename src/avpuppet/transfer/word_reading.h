// A lip-reader's test that needs no panel: can a visual-only word classifier, trained on the
// speaker's tracked mouth, read the avatar's render as well as the speaker's own video?
//
// GRID sentences have six slots (command, colour, preposition, letter, digit, adverb), each word
// from a small closed set. A word is seen as its mouth movement over its aligned interval (one
// frame either side): the inner-lip opening, mouth width and jaw drop (face_measures.h) sampled
// at `samples` evenly spaced times, each measure first normalised by its face's own median and
// 5th-95th percentile spread over all clips (the speaker's over the speaker's frames, the
// avatar's over the avatar's), so that a smaller avatar mouth is not by itself a different word.
// Leave one clip out: for each clip, a nearest-neighbour classifier per slot is trained on the
// speaker's words of every other clip and reads that clip's words twice, from the speaker's
// track and from the avatar's. The ratio of the two accuracies is the avatar's legibility
// relative to the speaker's (1: as legible).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avpuppet/transfer/transfer_eval.h"

namespace avp::transfer {

inline constexpr std::array<const char*, 6> kGridSlots = {"command", "colour", "preposition",
                                                          "letter",  "digit",  "adverb"};

struct WordReadingOptions {
  int samples = 8;     // time samples per measure and word
  int neighbours = 1;  // k of the k-nearest-neighbour vote (ties: the nearest)
};

struct SlotScore {
  int words = 0;  // words read (one per clip with six words and both faces in the word)
  int speaker_correct = 0, avatar_correct = 0;
  int classes = 0;  // distinct words of the slot in the clips
};

struct WordReading {
  std::array<SlotScore, kGridSlots.size()> slots{};
  int clips = 0;  // clips read (six words in the alignment)
  int words = 0, speaker_correct = 0, avatar_correct = 0;
  double SpeakerAccuracy() const { return words ? double(speaker_correct) / words : kNaN; }
  double AvatarAccuracy() const { return words ? double(avatar_correct) / words : kNaN; }
  // The avatar's accuracy over the speaker's.
  double Ratio() const { return speaker_correct ? double(avatar_correct) / speaker_correct : kNaN; }
};

// Needs at least 3 clips with six-word alignments; otherwise the result has no words.
WordReading ReadWords(const std::vector<ClipTransfer>& clips,
                      const WordReadingOptions& options = {});
std::string FormatWordReading(const WordReading& reading);

}  // namespace avp::transfer
