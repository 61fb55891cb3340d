// Frame selection by vector quantisation (paper section 3.4): cluster a speaker's feature
// vectors into k codewords and keep, for each codeword, the frame nearest to it. The frames
// kept are few and as different from each other as the speaker's repertoire allows, so a person
// annotates a hundred frames instead of thousands, and rare states (a blink, a wide-open mouth)
// get their own codeword instead of being drowned by the common ones.
#pragma once

#include <vector>

namespace avp::appearance {

struct SelectionOptions {
  double fraction = 0.028;  // k = round(fraction * frames); the paper: ~1.7 % per eye, 2.8 % mouth
  int min_count = 8;        // never fewer codewords (short inputs)
  int attempts = 3;         // k-means restarts; the most compact clustering wins
  unsigned seed = 1;        // the selection is reproducible
};

// Indices into `features` (all of one length), one per codeword, ascending; at most
// features.size() of them. Throws std::invalid_argument for empty input or ragged vectors.
std::vector<int> SelectFrames(const std::vector<std::vector<float>>& features,
                              const SelectionOptions& options);

}  // namespace avp::appearance
