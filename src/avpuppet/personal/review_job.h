// `avpuppet select-landmark-frames` as a library call: track a speaker's videos with the generic
// tracker and choose the frames a person should check before a personal tracker is trained -
// the doubtful ones (low tracking confidence, or landmarks the speaker's articulatory model
// cannot explain), worst first, and a spread of the speaker's trusted shapes (vector
// quantisation of the articulatory parameters), so the person also confirms the common ones.
// Writes a landmark review folder (landmark_review.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avpuppet/personal/landmark_review.h"
#include "avpuppet/personal/speaker_frames.h"

namespace avp::personal {

struct ReviewJobOptions {
  SpeakerFramesOptions speaker;  // keep_crops is ignored; its progress sees the crops' pass too
  int count = 40;                // frames to review
  double doubtful_share = 0.5;   // at most this share of them doubtful, the rest coverage
  int min_gap = 10;              // frames between two doubtful picks of one video
};

struct ReviewJobResult {
  LandmarkReview review;
  int frames = 0, faces = 0, trusted = 0;
  int doubtful = 0;  // untrusted faces, of which some were chosen
};

// Writes the review folder `output`, which must not exist or be empty (corrections are a
// person's work: never overwritten); it is assembled under a temporary name and appears
// complete or not at all. Throws std::runtime_error for an input that cannot be decoded, too
// few faces, or an output that cannot be written.
ReviewJobResult SelectFramesForReview(const std::vector<std::string>& videos,
                                      const std::filesystem::path& output,
                                      const ReviewJobOptions& options);

}  // namespace avp::personal
