// `avpuppet bench track`: speed and agreement of avpuppet's tracker against dlib's documented
// use, on the same clip, in one process.
//
// Three runs over each clip:
//  - decode: read every frame, nothing else (the floor for any tracker);
//  - dlib:   get_frontal_face_detector() + shape_predictor on every frame (largest face), the
//            way dlib's examples use them;
//  - track:  avpuppet's TrackVideo (detect once, track, verify; decode on a second thread).
// Agreement: the mean normalised difference between track's and dlib's landmarks on the frames
// both found a face (mean point distance / dlib's inter-ocular distance): drift shows here.
// Start-up: what each pays before its first frame (loading the models: dlib deserialises its
// shape_predictor file, avpuppet maps its flat cached copy), which a whole command adds to the
// tracking itself.
#pragma once

#include <filesystem>
#include <vector>

#include "avpuppet/core/types.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::eval {

// Mean over frames where both succeed of NormalisedMeanError(a, b); and how many there were.
struct TrackAgreement {
  int frames_compared = 0;
  int frames_only_a = 0;  // a found a face, b did not
  int frames_only_b = 0;
  double mean_normalised_difference = 0.0;
  double max_normalised_difference = 0.0;
};
TrackAgreement CompareTracks(const std::vector<TrackRecord>& a, const std::vector<TrackRecord>& b);

// Frame-to-frame motion of the points that barely move in speech - the nose bridge (27-30) and
// the eye corners (36, 39, 42, 45) - as a share of the inter-ocular distance, averaged over
// consecutive frames that both have a face. On a talker with a still head it is mostly the
// tracker's own jitter, which a lip-reading avatar would show as a shaking face.
double StablePointJitter(const std::vector<TrackRecord>& records);

// dlib's documented use on every frame of a clip: HOG detection, predictor on the largest box.
// `seconds` gets the time of the frames, `startup_seconds` that of loading the models.
std::vector<TrackRecord> DetectEveryFrameWithDlib(const video::SourceOptions& source,
                                                  const std::filesystem::path& model,
                                                  double* seconds,
                                                  double* startup_seconds = nullptr);

struct ClipBench {
  std::filesystem::path clip;
  int frames = 0;
  double decode_fps = 0.0;
  double dlib_fps = 0.0;
  double track_fps = 0.0;
  double dlib_startup_s = 0.0;   // detector + shape_predictor loaded
  double track_startup_s = 0.0;  // CreateFaceTracker: detector, verifier, landmark model
  TrackAgreement agreement;      // track vs dlib
  double track_jitter = 0.0;     // StablePointJitter of each
  double dlib_jitter = 0.0;
  tracking::TrackerStats stats;
};

struct BenchOptions {
  tracking::TrackingOptions tracking;
  int repeats = 1;  // decode and track runs are repeated and the fastest kept
};

ClipBench BenchTrack(const std::filesystem::path& clip, const BenchOptions& options);

}  // namespace avp::eval
