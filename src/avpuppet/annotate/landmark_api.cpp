#include "avpuppet/annotate/landmark_api.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "avpuppet/annotate/item_error.h"

namespace avp::annotate {
namespace {

using nlohmann::json;
using personal::Correction;
using personal::LandmarkCorrections;
using personal::LandmarkReview;
using personal::ReviewDecision;
using personal::ReviewItem;

json PointsJson(const Shape68& shape) {
  json points = json::array();
  for (const Point2& p : shape.points) points.push_back({p.x, p.y});
  return points;
}

Shape68 ParsePoints(const std::string& id, const json& points) {
  if (!points.is_array() || points.size() != std::size_t(kLandmarkCount))
    RejectItem(id, "points must be 68 [x, y] pairs");
  Shape68 shape;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const json& p = points[k];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      RejectItem(id, "point " + std::to_string(k) + " is not an [x, y] pair of numbers");
    shape.points[k] = {p[0].get<double>(), p[1].get<double>()};
    if (!std::isfinite(shape.points[k].x) || !std::isfinite(shape.points[k].y))
      RejectItem(id, "point " + std::to_string(k) + " is not finite");
  }
  return shape;
}

}  // namespace

std::string ReviewJson(const LandmarkReview& review, const LandmarkCorrections& corrections,
                       const std::string& folder) {
  json items = json::array();
  for (const ReviewItem& item : review.items) {
    json e = {{"id", item.id},
              {"input", item.input},
              {"frame", item.frame},
              {"timestamp_s", item.timestamp_s},
              {"reason", item.reason},
              {"confidence", item.confidence},
              {"residual_z", item.residual_z},
              {"image_url", "/frames/" + item.id + ".png"},
              {"tracked", PointsJson(item.tracked)},
              {"decision", nullptr},
              {"points", nullptr}};
    if (const auto it = corrections.items.find(item.id); it != corrections.items.end()) {
      e["decision"] = personal::DecisionName(it->second.decision);
      if (it->second.decision != ReviewDecision::kRejected)
        e["points"] = PointsJson(it->second.points);
    }
    items.push_back(std::move(e));
  }
  int counts[3] = {0, 0, 0};
  for (const auto& [id, c] : corrections.items) ++counts[int(c.decision)];
  const json j = {{"folder", folder},
                  {"digest", review.digest},
                  {"total", review.items.size()},
                  {"reviewed", corrections.items.size()},
                  {"corrected", counts[int(ReviewDecision::kCorrected)]},
                  {"accepted", counts[int(ReviewDecision::kAccepted)]},
                  {"rejected", counts[int(ReviewDecision::kRejected)]},
                  {"items", std::move(items)}};
  return j.dump();
}

std::vector<std::string> ApplyLandmarkUpdates(const LandmarkReview& review, std::string_view body,
                                              LandmarkCorrections* corrections) {
  json updates;
  try {
    updates = json::parse(body);
  } catch (const json::parse_error&) {
    throw std::invalid_argument("the body is not valid JSON");
  }
  if (!updates.is_object() || updates.empty())
    throw std::invalid_argument("expected {\"ID\": {\"decision\": ...}, ...}");
  LandmarkCorrections next = *corrections;
  std::vector<std::string> ids;
  for (const auto& [id, update] : updates.items()) {
    const ReviewItem* item = review.Find(id);
    if (item == nullptr) RejectItem(id, "not in this review");
    ids.push_back(id);
    if (update.is_null()) {
      next.items.erase(id);
      continue;
    }
    if (!update.is_object() || !update.contains("decision") || !update["decision"].is_string())
      RejectItem(id, "expected {\"decision\": \"corrected\" | \"accepted\" | \"rejected\", ...}");
    for (const auto& [key, value] : update.items())
      if (key != "decision" && key != "points")
        RejectItem(id, "unexpected key '" + key.substr(0, 20) + "'");
    Correction c;
    try {
      c.decision = personal::ParseDecision(update["decision"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      RejectItem(id, e.what());
    }
    switch (c.decision) {
      case ReviewDecision::kCorrected:
        if (!update.contains("points")) RejectItem(id, "a correction needs its points");
        c.points = ParsePoints(id, update["points"]);
        if (const int k = personal::FarPoint(*item, c.points); k >= 0)
          RejectItem(id, "point " + std::to_string(k) + " lies far outside the face");
        break;
      case ReviewDecision::kAccepted:
        if (update.contains("points"))
          RejectItem(id, "accepted takes no points (it keeps the tracked ones)");
        c.points = item->tracked;
        break;
      case ReviewDecision::kRejected:
        if (update.contains("points")) RejectItem(id, "rejected takes no points");
        break;
    }
    next.items[id] = c;
  }
  *corrections = std::move(next);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::string ReviewProgress(const LandmarkReview& review, const LandmarkCorrections& corrections) {
  int counts[3] = {0, 0, 0};
  for (const auto& [id, c] : corrections.items) ++counts[int(c.decision)];
  return std::to_string(corrections.items.size()) + " of " + std::to_string(review.items.size()) +
         " frames reviewed (" + std::to_string(counts[0]) + " corrected, " +
         std::to_string(counts[1]) + " accepted, " + std::to_string(counts[2]) + " rejected)";
}

}  // namespace avp::annotate
