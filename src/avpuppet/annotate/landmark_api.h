// What the landmark correction page and the server say to each other, as JSON text: the review
// folder's frames with their decisions (GET /api/review) and decision updates (POST
// /api/landmarks). Kept apart from the HTTP server so the rules are tested without sockets.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/personal/landmark_review.h"

namespace avp::annotate {

// The page's view of the review:
//   {"folder", "digest", "total", "reviewed", "corrected", "accepted", "rejected",
//    "items": [{"id", "input", "frame", "timestamp_s", "reason", "confidence", "residual_z",
//               "image_url", "tracked": [[x, y] x 68],
//               "decision": null | "corrected" | "accepted" | "rejected",
//               "points": null | [[x, y] x 68]}]}
// in the review's order, points in crop pixels.
std::string ReviewJson(const personal::LandmarkReview& review,
                       const personal::LandmarkCorrections& corrections, const std::string& folder);

// Merges a POST /api/landmarks body into `corrections`:
//   {"ID": {"decision": "corrected", "points": [[x, y] x 68]}}   the person's landmarks
//   {"ID": {"decision": "accepted"}}                               the tracked ones are right
//   {"ID": {"decision": "rejected"}}                               not a training frame
//   {"ID": null}                                                   undecided again
// Returns the ids changed, sorted. All or nothing: on any error `corrections` is left as it was
// and std::invalid_argument is thrown with a one-line message naming the item (malformed JSON,
// an unknown id, an unknown decision, points missing or not 68 numbers pairs, a point far off
// the face).
std::vector<std::string> ApplyLandmarkUpdates(const personal::LandmarkReview& review,
                                              std::string_view body,
                                              personal::LandmarkCorrections* corrections);

// "K of N frames reviewed (c corrected, a accepted, r rejected)".
std::string ReviewProgress(const personal::LandmarkReview& review,
                           const personal::LandmarkCorrections& corrections);

}  // namespace avp::annotate
