// Test-only inputs for the parameter pipeline with known answers: the synthetic talking face of
// articulatory/testing as a landmark table, or as an image folder with a face tracker that
// knows where the landmarks are (no models, no shared data).
#pragma once

#include <filesystem>
#include <memory>
#include <set>
#include <vector>

#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/tracking/face_tracker.h"

namespace avp::pipeline::testing {

using articulatory::testing::SyntheticFrame;

// Writes `frames` as a landmark CSV (`avpuppet track`'s format) at 25 frames/s, every frame a
// face. Returns `path`.
std::filesystem::path WriteLandmarkCsv(const std::filesystem::path& path,
                                       const std::vector<SyntheticFrame>& frames);

// An image folder, one 160x120 image per frame. Each image carries its frame number in its
// first pixel (blue + 256 green); red = 255 marks the `faceless` frames.
struct SyntheticVideo {
  std::vector<SyntheticFrame> frames;
  std::set<int> faceless;        // frames where the tracker finds no face
  std::filesystem::path folder;  // frame_0000.png, ...
};
SyntheticVideo WriteSyntheticVideo(const std::filesystem::path& folder,
                                   std::vector<SyntheticFrame> frames, std::set<int> faceless);

// A FaceTracker whose detector, landmark model and verifier read the frame number from the image
// and answer with the video's observed landmarks (or no face). Keeps a pointer to `video`.
std::unique_ptr<tracking::FaceTracker> KnownTracker(const SyntheticVideo& video);

}  // namespace avp::pipeline::testing
