#include "avpuppet/personal/landmark_review.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/json_fields.h"
#include "avpuppet/core/paths.h"
#include "avpuppet/video/image_io.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;
using json_fields::Fail;
using json_fields::Field;
using json_fields::Integer;
using json_fields::Number;
using json_fields::String;
using nlohmann::json;

constexpr const char* kReviewFormat = "avpuppet-landmark-review";
constexpr const char* kCorrectionsFormat = "avpuppet-landmark-corrections";
constexpr int kVersion = 1;
constexpr const char* kReviewFile = "landmark_review.json";
constexpr const char* kCorrectionsFile = "landmark_corrections.json";

json ShapeJson(const Shape68& shape) {
  json points = json::array();
  // Hundredths of a pixel: finer than any person or tracker places a landmark.
  for (const Point2& p : shape.points)
    points.push_back({std::round(p.x * 100) / 100, std::round(p.y * 100) / 100});
  return points;
}

Shape68 ReadShape(const json& j, const std::string& source) {
  if (!j.is_array() || j.size() != std::size_t(kLandmarkCount))
    Fail(source, "needs " + std::to_string(kLandmarkCount) + " landmarks");
  Shape68 shape;
  for (std::size_t k = 0; k < j.size(); ++k) {
    if (!j[k].is_array() || j[k].size() != 2) Fail(source, "a landmark is not [x, y]");
    shape.points[k] = {Number(j[k][0], source, "x"), Number(j[k][1], source, "y")};
  }
  return shape;
}

void CheckCorrections(const LandmarkReview& review, const LandmarkCorrections& corrections,
                      const std::string& source) {
  if (corrections.review_digest != review.digest)
    Fail(source, "belongs to another review (digest " + corrections.review_digest + ", " +
                     kReviewFile + " " + review.digest + ")");
  for (const auto& [id, c] : corrections.items) {
    const ReviewItem* item = review.Find(id);
    if (item == nullptr) Fail(source, "unknown item " + id);
    if (c.decision == ReviewDecision::kRejected) continue;
    if (const int k = FarPoint(*item, c.points); k >= 0)
      Fail(source, "item " + id + ": landmark " + std::to_string(k) + " lies far outside the face");
  }
}

}  // namespace

int FarPoint(const ReviewItem& item, const Shape68& shape) {
  const Box face = BoundingBox(item.tracked);
  const double m = kPointMargin;
  for (int k = 0; k < kLandmarkCount; ++k) {
    const Point2 p = shape[k];
    if (!(p.x >= face.left - m * face.width && p.x <= face.Right() + m * face.width &&
          p.y >= face.top - m * face.height && p.y <= face.Bottom() + m * face.height))
      return k;
  }
  return -1;
}

const ReviewItem* LandmarkReview::Find(const std::string& id) const {
  for (const ReviewItem& item : items)
    if (item.id == id) return &item;
  return nullptr;
}

const char* DecisionName(ReviewDecision decision) {
  switch (decision) {
    case ReviewDecision::kCorrected:
      return "corrected";
    case ReviewDecision::kAccepted:
      return "accepted";
    case ReviewDecision::kRejected:
      return "rejected";
  }
  return "?";
}

ReviewDecision ParseDecision(const std::string& name) {
  for (ReviewDecision d :
       {ReviewDecision::kCorrected, ReviewDecision::kAccepted, ReviewDecision::kRejected})
    if (name == DecisionName(d)) return d;
  throw std::invalid_argument("decision must be corrected, accepted or rejected, not '" +
                              name.substr(0, 40) + "'");
}

LandmarkReview ReadLandmarkReview(const fs::path& dir) {
  const fs::path path = dir / kReviewFile;
  const std::string source = path.string();
  const std::string text = json_fields::ReadText(path);
  const json j = json_fields::ParseText(text, source);
  json_fields::CheckFormat(j, kReviewFormat, kVersion, source);
  LandmarkReview review;
  for (const json& input : Field(j, "inputs", source))
    review.inputs.push_back(String(input, source, "inputs"));
  std::set<std::string> ids;
  for (const json& e : Field(j, "items", source)) {
    ReviewItem item;
    item.id = String(Field(e, "id", source), source, "id");
    const std::string where = source + ": item " + item.id;
    if (!ids.insert(item.id).second) Fail(source, "duplicate item id " + item.id);
    item.input = String(Field(e, "input", where), where, "input");
    item.frame = Integer(Field(e, "frame", where), where, "frame");
    item.timestamp_s = Number(Field(e, "timestamp_s", where), where, "timestamp_s");
    item.image = String(Field(e, "image", where), where, "image");
    if (!StaysInsideFolder(item.image)) Fail(where, "image must be a path inside the folder");
    const json& origin = Field(e, "origin", where);
    if (!origin.is_array() || origin.size() != 2) Fail(where, "origin must be [x, y]");
    item.origin = {Number(origin[0], where, "origin"), Number(origin[1], where, "origin")};
    item.reason = String(Field(e, "reason", where), where, "reason");
    item.confidence = Number(Field(e, "confidence", where), where, "confidence");
    item.residual_z = Number(Field(e, "residual_z", where), where, "residual_z");
    item.tracked = ReadShape(Field(e, "tracked", where), where);
    review.items.push_back(std::move(item));
  }
  review.digest = json_fields::Digest(text);
  return review;
}

void WriteLandmarkReview(const fs::path& dir, LandmarkReview* review) {
  json items = json::array();
  for (const ReviewItem& item : review->items)
    items.push_back({{"id", item.id},
                     {"input", item.input},
                     {"frame", item.frame},
                     {"timestamp_s", item.timestamp_s},
                     {"image", item.image},
                     {"origin", {item.origin.x, item.origin.y}},
                     {"reason", item.reason},
                     {"confidence", item.confidence},
                     {"residual_z", item.residual_z},
                     {"tracked", ShapeJson(item.tracked)}});
  const json j = {{"format", kReviewFormat},
                  {"version", kVersion},
                  {"inputs", review->inputs},
                  {"items", std::move(items)}};
  const std::string text = j.dump(1) + "\n";
  WriteFileAtomically(dir / kReviewFile, text);
  review->digest = json_fields::Digest(text);
}

LandmarkCorrections ReadLandmarkCorrections(const fs::path& dir, const LandmarkReview& review) {
  const fs::path path = dir / kCorrectionsFile;
  if (!fs::exists(path)) return LandmarkCorrections{review.digest, {}};
  const std::string source = path.string();
  const json j = json_fields::ParseFile(source);
  json_fields::CheckFormat(j, kCorrectionsFormat, kVersion, source);
  LandmarkCorrections c;
  c.review_digest = String(Field(j, "review", source), source, "review");
  const json& items = Field(j, "items", source);
  if (!items.is_object()) Fail(source, "items must be an object");
  for (const auto& [id, e] : items.items()) {
    const std::string where = source + ": item " + id;
    Correction correction;
    try {
      correction.decision = ParseDecision(String(Field(e, "decision", where), where, "decision"));
    } catch (const std::invalid_argument& error) {
      Fail(where, error.what());
    }
    if (correction.decision != ReviewDecision::kRejected)
      correction.points = ReadShape(Field(e, "points", where), where);
    c.items[id] = correction;
  }
  CheckCorrections(review, c, source);
  return c;
}

void WriteLandmarkCorrections(const fs::path& dir, const LandmarkReview& review,
                              const LandmarkCorrections& corrections) {
  const fs::path path = dir / kCorrectionsFile;
  CheckCorrections(review, corrections, path.string());
  json items = json::object();
  for (const auto& [id, c] : corrections.items) {
    json e = {{"decision", DecisionName(c.decision)}};
    if (c.decision != ReviewDecision::kRejected) e["points"] = ShapeJson(c.points);
    items[id] = std::move(e);
  }
  const json j = {{"format", kCorrectionsFormat},
                  {"version", kVersion},
                  {"review", corrections.review_digest},
                  {"items", std::move(items)}};
  WriteFileAtomically(path, j.dump(1) + "\n");
}

ReviewedFrames LoadReviewedFrames(const fs::path& dir) {
  if (!fs::is_regular_file(dir / kReviewFile))
    throw std::runtime_error(dir.string() + ": no " + kReviewFile +
                             " here (make one with avpuppet select-landmark-frames)");
  const LandmarkReview review = ReadLandmarkReview(dir);
  const LandmarkCorrections corrections = ReadLandmarkCorrections(dir, review);
  ReviewedFrames result;
  for (const ReviewItem& item : review.items) {
    const auto it = corrections.items.find(item.id);
    if (it == corrections.items.end()) continue;
    const Correction& c = it->second;
    if (c.decision == ReviewDecision::kRejected) {
      result.rejected.emplace_back(item.input, item.frame);
      continue;
    }
    ReviewedFrame frame{item.input, item.frame, video::LoadImage(dir / item.image), c.points};
    result.frames.push_back(std::move(frame));
    ++(c.decision == ReviewDecision::kCorrected ? result.corrected : result.accepted);
  }
  return result;
}

}  // namespace avp::personal
