// The landmark page's API without sockets: the review as JSON, and decision updates.
#include "avpuppet/annotate/landmark_api.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "avpuppet/annotate/testing/fixture_review.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::annotate {
namespace {

using nlohmann::json;
using personal::ReviewDecision;

std::string ErrorOf(const personal::LandmarkReview& review, const std::string& body,
                    personal::LandmarkCorrections* corrections) {
  try {
    ApplyLandmarkUpdates(review, body, corrections);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(LandmarkApi, ReviewJsonShowsTrackedPointsAndDecisions) {
  avp::testing::TempDir dir;
  const personal::LandmarkReview review = testing::WriteFixtureReview(dir.path());
  personal::LandmarkCorrections corrections{review.digest, {}};
  Shape68 moved = review.items[0].tracked;
  moved[landmark::kChin].y += 3;
  corrections.items["frame-001"] = {ReviewDecision::kCorrected, moved};
  corrections.items["frame-003"] = {ReviewDecision::kRejected, {}};
  const json j = json::parse(ReviewJson(review, corrections, "some/folder"));
  EXPECT_EQ(j["folder"], "some/folder");
  EXPECT_EQ(j["digest"], review.digest);
  EXPECT_EQ(j["reviewed"], 2);
  EXPECT_EQ(j["corrected"], 1);
  EXPECT_EQ(j["rejected"], 1);
  EXPECT_EQ(j["items"][0]["decision"], "corrected");
  EXPECT_DOUBLE_EQ(j["items"][0]["points"][landmark::kChin][1].get<double>(),
                   moved[landmark::kChin].y);
  EXPECT_DOUBLE_EQ(j["items"][0]["tracked"][landmark::kChin][1].get<double>(),
                   review.items[0].tracked[landmark::kChin].y);
  EXPECT_TRUE(j["items"][1]["decision"].is_null());
  EXPECT_EQ(j["items"][2]["decision"], "rejected");
  EXPECT_TRUE(j["items"][2]["points"].is_null());
  EXPECT_EQ(j["items"][2]["image_url"], "/frames/frame-003.png");
  EXPECT_EQ(ReviewProgress(review, corrections),
            "2 of 3 frames reviewed (1 corrected, 0 accepted, 1 rejected)");
}

TEST(LandmarkApi, UpdatesAreAllOrNothingAndNameTheItem) {
  avp::testing::TempDir dir;
  const personal::LandmarkReview review = testing::WriteFixtureReview(dir.path());
  personal::LandmarkCorrections c{review.digest, {}};
  EXPECT_EQ(ApplyLandmarkUpdates(review, R"({"frame-003": {"decision": "accepted"},
                                            "frame-001": {"decision": "rejected"}})",
                                 &c),
            (std::vector<std::string>{"frame-001", "frame-003"}));
  EXPECT_EQ(c.items.at("frame-003").points, review.items[2].tracked);  // accepted: the tracked ones
  const personal::LandmarkCorrections before = c;
  const auto unchanged = [&] {
    return c.items.size() == before.items.size() &&
           c.items.at("frame-001").decision == ReviewDecision::kRejected;
  };
  EXPECT_EQ(ErrorOf(review, R"({"frame-002": {"decision": "accepted", "points": []}})", &c),
            "item 'frame-002': accepted takes no points (it keeps the tracked ones)");
  EXPECT_EQ(ErrorOf(review, R"({"frame-002": {"decision": "corrected", "points": [[1, 2]]}})", &c),
            "item 'frame-002': points must be 68 [x, y] pairs");
  json points = json::array();
  for (int k = 0; k < kLandmarkCount; ++k) points.push_back({100, k == 5 ? json("x") : json(90)});
  EXPECT_EQ(
      ErrorOf(review, json{{"frame-002", {{"decision", "corrected"}, {"points", points}}}}.dump(),
              &c),
      "item 'frame-002': point 5 is not an [x, y] pair of numbers");
  EXPECT_EQ(ErrorOf(review, R"({"frame-002": {"decision": "rejected", "why": "blur"}})", &c),
            "item 'frame-002': unexpected key 'why'");
  EXPECT_EQ(ErrorOf(review, R"({"frame-001": null, "frame-9": {"decision": "rejected"}})", &c),
            "item 'frame-9': not in this review");
  EXPECT_EQ(ErrorOf(review, "{}", &c), "expected {\"ID\": {\"decision\": ...}, ...}");
  EXPECT_EQ(ErrorOf(review, "{", &c), "the body is not valid JSON");
  EXPECT_TRUE(unchanged());
}

}  // namespace
}  // namespace avp::annotate
