// Test-only: a small synthetic landmark review folder for the annotation server's tests, so they
// need no video and no landmark model. Three frames, frame-001 .. frame-003, each a drawn face
// (skin, eyes, brows, mouth) of 200 x 220 pixels with the synthetic neutral face's 68 landmarks
// on it (frame-002's mouth a little open); no decisions yet.
#pragma once

#include <filesystem>

#include "avpuppet/personal/landmark_review.h"

namespace avp::annotate::testing {

// Writes landmark_review.json and frames/*.png into `dir` (created if needed) and returns the
// review as written (with its digest).
personal::LandmarkReview WriteFixtureReview(const std::filesystem::path& dir);

}  // namespace avp::annotate::testing
