// Landmark review folders: frames of a speaker's videos that a person checks and corrects before
// a personal tracker is trained on them. `avpuppet select-landmark-frames` writes one:
//
//   landmark_review.json       what was chosen: per item its source frame, why it was chosen,
//                              the face crop and the generic tracker's 68 landmarks on it
//                              (never edited by hand)
//   landmark_corrections.json  what a person decided per item (`avpuppet annotate` edits it):
//                              corrected landmarks, "the tracked ones are right", or "reject
//                              this frame"; items not yet reviewed are absent
//   frames/ID.png              each item's face crop at the video's own resolution
//
// `avpuppet train-tracker --corrections DIR` trains on the corrected and accepted frames (the
// crop and the person's landmarks, as they are) and leaves the rejected ones out.
// landmark_corrections.json carries the digest of the review it belongs to.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::personal {

struct ReviewItem {
  std::string id;     // "frame-007": unique, also the crop's file stem
  std::string input;  // the video as given
  int frame = 0;      // index in that input
  double timestamp_s = 0.0;
  std::string image;   // relative to the folder: "frames/frame-007.png"
  Point2 origin;       // the crop's top-left pixel in the video frame
  std::string reason;  // why a person should look: "low confidence", "model residual", "coverage"
  double confidence = 0.0;  // the generic tracker's
  double residual_z = 0.0;  // articulatory-model residual, robust SDs above the median
  Shape68 tracked;          // the generic tracker's landmarks, in crop pixels
};

struct LandmarkReview {
  std::vector<std::string> inputs;
  std::vector<ReviewItem> items;
  std::string digest;  // of landmark_review.json's content; set by Read/WriteLandmarkReview

  const ReviewItem* Find(const std::string& id) const;
};

enum class ReviewDecision {
  kCorrected,  // a person moved landmarks: `points` are theirs
  kAccepted,   // a person found the tracked landmarks right: `points` are the tracked ones
  kRejected,   // not a usable training frame (occluded, blurred, not the speaker)
};
const char* DecisionName(ReviewDecision decision);
// Throws std::invalid_argument for anything but "corrected", "accepted" or "rejected".
ReviewDecision ParseDecision(const std::string& name);

struct Correction {
  ReviewDecision decision = ReviewDecision::kAccepted;
  Shape68 points;  // in crop pixels; unused when rejected
};

struct LandmarkCorrections {
  std::string review_digest;
  std::map<std::string, Correction> items;  // by item id; unreviewed items are absent
};

// Reads `dir`/landmark_review.json. Throws std::runtime_error naming the file for a missing or
// malformed file, a wrong format or version, duplicate ids, or a landmark count other than 68.
LandmarkReview ReadLandmarkReview(const std::filesystem::path& dir);
// Writes `dir`/landmark_review.json atomically and sets review->digest.
void WriteLandmarkReview(const std::filesystem::path& dir, LandmarkReview* review);

// Reads `dir`/landmark_corrections.json (none yet: no decisions) and checks it against
// `review`: the digest, every id known, 68 finite points near the tracked face (kPointMargin).
// Throws std::runtime_error naming the file and the item.
LandmarkCorrections ReadLandmarkCorrections(const std::filesystem::path& dir,
                                            const LandmarkReview& review);
// Validates as above, then writes `dir`/landmark_corrections.json atomically.
void WriteLandmarkCorrections(const std::filesystem::path& dir, const LandmarkReview& review,
                              const LandmarkCorrections& corrections);

// A decision's points must lie within this margin (in face sizes: the tracked landmarks'
// bounding box) around the tracked face: further out is a slip of the mouse, not a landmark.
inline constexpr double kPointMargin = 0.5;
// The first landmark of `shape` that lies further out than that, or -1. Non-finite points are
// far out.
int FarPoint(const ReviewItem& item, const Shape68& shape);

// A training frame a person vouched for: the crop and its landmarks.
struct ReviewedFrame {
  std::string input;
  int frame = 0;
  Image crop;
  Shape68 shape;  // in crop pixels
};
struct ReviewedFrames {
  std::vector<ReviewedFrame> frames;                  // corrected and accepted
  std::vector<std::pair<std::string, int>> rejected;  // (input, frame)
  int corrected = 0;
  int accepted = 0;
};
// The decisions of the review folder `dir`, with the crops loaded. Throws std::runtime_error for
// a folder without landmark_review.json, a crop that does not load, or bad corrections.
ReviewedFrames LoadReviewedFrames(const std::filesystem::path& dir);

}  // namespace avp::personal
