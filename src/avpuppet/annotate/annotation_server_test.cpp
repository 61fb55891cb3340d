// The annotation server over real HTTP on 127.0.0.1, on a synthetic selection folder.
#include "avpuppet/annotate/annotation_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <fstream>
#include <iterator>
#include <thread>

#include "avpuppet/annotate/testing/fixture_review.h"
#include "avpuppet/annotate/testing/fixture_selection.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A server on a free port, serving on its own thread for the test's lifetime.
class AnnotationServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::WriteFixtureSelection(dir_.path());
    server_ = std::make_unique<AnnotationServer>(dir_.path(), AnnotationServerOptions{.port = 0});
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Serve(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(60);  // the first avatar creates the GL context
  }
  void TearDown() override {
    server_->Stop();
    thread_.join();
  }

  // The avatar view's PNG for `query`, decoded; empty if the reply is not a PNG image.
  cv::Mat Avatar(const std::string& query) {
    const auto reply = client_->Get("/api/avatar.png?" + query);
    if (!reply || reply->status != 200) return {};
    EXPECT_EQ(reply->get_header_value("Content-Type"), "image/png");
    try {
      return video::AsMat(video::DecodeImage(reply->body, "avatar.png")).clone();
    } catch (const std::runtime_error&) {
      return {};
    }
  }

  int Status(const httplib::Result& reply) { return reply ? reply->status : -1; }

  int Post(const std::string& body) {
    return Status(client_->Post("/api/labels", body, "application/json"));
  }

  avp::testing::TempDir dir_;
  std::unique_ptr<AnnotationServer> server_;
  int port_ = 0;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

double Difference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_L1) / static_cast<double>(a.total());
}

TEST_F(AnnotationServerTest, ServesThePage) {
  const auto reply = client_->Get("/");
  ASSERT_EQ(Status(reply), 200);
  EXPECT_NE(reply->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(reply->body.find("id=\"avatar\""), std::string::npos);
  EXPECT_NE(reply->body.find("/api/selection"), std::string::npos);
}

// As the experiment server: a page on another domain pointed at 127.0.0.1 (DNS rebinding) sends
// its own Host and is refused, so it can neither read the selection (with its absolute paths)
// nor write labels; a request with two Host headers is refused too.
TEST_F(AnnotationServerTest, RefusesAForeignOrADoubleHost) {
  const std::string own = "127.0.0.1:" + std::to_string(port_);
  EXPECT_EQ(Status(client_->Get("/api/selection", {{"Host", own}})), 200);
  EXPECT_EQ(
      Status(client_->Get("/api/selection", {{"Host", "evil.example:" + std::to_string(port_)}})),
      403);
  EXPECT_EQ(
      Status(client_->Post("/api/labels", {{"Host", "evil.example"}}, "{}", "application/json")),
      403);
  EXPECT_EQ(Status(client_->Get("/api/selection", {{"Host", own}, {"Host", "evil.example"}})), 400);
  // A body that is not UTF-8: 400 with a JSON error, not an empty 500.
  const httplib::Result bad = client_->Post("/api/labels", "{\"\xff\": 1}", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("\"error\""), std::string::npos) << bad->body;
}

TEST_F(AnnotationServerTest, ListsTheSelectionWithItsLabels) {
  const auto reply = client_->Get("/api/selection");
  ASSERT_EQ(Status(reply), 200);
  const json j = json::parse(reply->body);
  EXPECT_EQ(j["total"], 4);
  EXPECT_EQ(j["labelled"], 0);
  ASSERT_EQ(j["items"].size(), 4u);
  EXPECT_EQ(j["items"][0]["id"], "eye_l-000");
  EXPECT_EQ(j["items"][0]["label"]["source"], "landmarks");
  EXPECT_DOUBLE_EQ(j["items"][0]["label"]["eyelid"].get<double>(), 0.15);
  EXPECT_EQ(j["items"][2]["region"], "mouth");
  EXPECT_TRUE(j["items"][2]["label"].is_null());
  EXPECT_EQ(j["items"][3]["crop_url"], "/crops/mouth-003.png");
}

TEST_F(AnnotationServerTest, ServesCropsAndNothingElseOfTheFolder) {
  const auto crop = client_->Get("/crops/mouth-002.png");
  ASSERT_EQ(Status(crop), 200);
  EXPECT_EQ(crop->body, ReadFile(dir_ / "crops/mouth-002.png"));
  EXPECT_EQ(Status(client_->Get("/crops/mouth-999.png")), 404);
  EXPECT_EQ(Status(client_->Get("/crops/../selection.json")), 404);
  EXPECT_EQ(Status(client_->Get("/crops/..%2Fselection.json")), 404);
  EXPECT_EQ(Status(client_->Get("/crops/..%2Fannotations.json%00.png")), 404);
  EXPECT_EQ(Status(client_->Get("/crops/%2e%2e%2f%2e%2e%2fetc%2fpasswd.png")), 404);
  EXPECT_EQ(Status(client_->Get("/selection.json")), 404);
  EXPECT_EQ(Status(client_->Get("/annotations.json")), 404);
}

TEST_F(AnnotationServerTest, AvatarFollowsTheEyelid) {
  const cv::Mat open = Avatar("region=eye_l&eyelid=0");
  const cv::Mat closed = Avatar("region=eye_l&eyelid=1");
  ASSERT_FALSE(open.empty());
  ASSERT_FALSE(closed.empty());
  EXPECT_EQ(open.cols, kAvatarViewWidth);
  EXPECT_EQ(open.rows, kAvatarViewHeight);
  EXPECT_GT(Difference(open, closed), 1.0);
  // The same values give the same picture.
  EXPECT_EQ(Difference(open, Avatar("region=eye_l&eyelid=0")), 0.0);
}

TEST_F(AnnotationServerTest, AvatarFollowsTheTongue) {
  const cv::Mat back = Avatar("region=mouth&tb=-2");
  const cv::Mat front = Avatar("region=mouth&tb=2&td=0&ttv=0&tth=0");
  ASSERT_FALSE(back.empty());
  ASSERT_FALSE(front.empty());
  EXPECT_GT(Difference(back, front), 0.5);
}

TEST_F(AnnotationServerTest, AvatarRejectsBadQueries) {
  EXPECT_EQ(Status(client_->Get("/api/avatar.png")), 400);
  EXPECT_EQ(Status(client_->Get("/api/avatar.png?region=nose")), 400);
  EXPECT_EQ(Status(client_->Get("/api/avatar.png?region=eye_l&eyelid=2")), 400);
  EXPECT_EQ(Status(client_->Get("/api/avatar.png?region=mouth&tb=abc")), 400);
  EXPECT_EQ(Status(client_->Get("/api/avatar.png?region=mouth&ttv=-3.5")), 400);
}

TEST_F(AnnotationServerTest, SavingWritesAnnotationsAsAPersonsLabels) {
  ASSERT_EQ(Post(R"({"eye_r-001": {"eyelid": 0.42}})"), 200);
  const auto reply = client_->Post(
      "/api/labels",
      R"({"mouth-002": {"tongue_tb": 1.5, "tongue_td": -0.25, "tongue_ttv": 0.75, "tongue_tth": 0}})",
      "application/json");
  ASSERT_EQ(Status(reply), 200);
  const json j = json::parse(reply->body);
  EXPECT_EQ(j["labelled"], 2);
  EXPECT_EQ(j["labels"]["mouth-002"]["source"], "person");

  const appearance::Annotations saved =
      appearance::ReadAnnotations(dir_.path(), appearance::ReadSelection(dir_.path()));
  EXPECT_DOUBLE_EQ(*saved.labels.at("eye_r-001").eyelid, 0.42);
  EXPECT_EQ(saved.labels.at("eye_r-001").source, "person");
  EXPECT_EQ(*saved.labels.at("mouth-002").tongue, (TongueShape{1.5, -0.25, 0.75, 0}));
  EXPECT_EQ(saved.labels.at("mouth-002").source, "person");
  // Untouched: the pre-filled eyelid of the other eye.
  EXPECT_EQ(saved.labels.at("eye_l-000").source, "landmarks");
  EXPECT_FALSE(saved.labels.count("mouth-003"));
}

TEST_F(AnnotationServerTest, BadLabelsAre400AndLeaveTheFileAlone) {
  const std::string before = ReadFile(dir_ / "annotations.json");
  const auto reply =
      client_->Post("/api/labels", R"({"eye_x-123": {"eyelid": 0.5}})", "application/json");
  ASSERT_EQ(Status(reply), 400);
  EXPECT_EQ(json::parse(reply->body)["error"], "item 'eye_x-123': no such item in the selection");
  EXPECT_EQ(Post(R"({"eye_l-000": {"eyelid": 1.01}})"), 400);
  EXPECT_EQ(Post(R"({"mouth-002": {"tongue_tb": 4, "tongue_td": 0, "tongue_ttv": 0,
                                   "tongue_tth": 0}})"),
            400);
  EXPECT_EQ(Post(R"({"eye_l-000": {"eyelid": 0.5}, "mouth-002": {"eyelid": 0.5}})"), 400);
  EXPECT_EQ(Post("not json"), 400);
  EXPECT_EQ(Status(client_->Post("/api/labels", R"({"eye_l-000": {"eyelid": 0.5}})", "text/plain")),
            415);
  EXPECT_EQ(ReadFile(dir_ / "annotations.json"), before);
}

TEST_F(AnnotationServerTest, TheFileOnDiskIsTheTruth) {
  // A label changed behind the server's back shows on the page and survives the next save.
  appearance::Selection selection = appearance::ReadSelection(dir_.path());
  appearance::Annotations edited = appearance::ReadAnnotations(dir_.path(), selection);
  edited.labels["mouth-003"] = {std::nullopt, TongueShape{1, 2, 3, -3}, "person"};
  appearance::WriteAnnotations(dir_.path(), selection, edited);
  ASSERT_EQ(Post(R"({"eye_l-000": {"eyelid": 0.5}})"), 200);
  const json j = json::parse(client_->Get("/api/selection")->body);
  EXPECT_EQ(j["items"][3]["label"]["tongue_ttv"], 3.0);
  EXPECT_EQ(j["labelled"], 2);
}

TEST_F(AnnotationServerTest, RefusesAPortInUse) {
  // Another server on the same folder and port must fail, not share the port.
  AnnotationServerOptions options;
  options.port = port_;
  AnnotationServer second(dir_.path(), options);
  EXPECT_NE(avp::testing::ErrorOf([&] { second.Bind(); }).find("cannot listen on 127.0.0.1:"),
            std::string::npos);
}

TEST(AnnotationServer, RefusesAFolderWithoutASelection) {
  avp::testing::TempDir dir;
  const std::string error = avp::testing::ErrorOf([&] { AnnotationServer(dir.path(), {}); });
  EXPECT_NE(error.find("no selection.json"), std::string::npos) << error;
}

TEST(AnnotationServer, RefusesAnnotationsOfAnotherSelection) {
  avp::testing::TempDir dir;
  appearance::Selection selection = testing::WriteFixtureSelection(dir.path());
  // Rewrite the selection with one item fewer: the old annotations no longer match it.
  selection.items.pop_back();
  appearance::WriteSelection(dir.path(), &selection);
  const std::string error = avp::testing::ErrorOf([&] { AnnotationServer(dir.path(), {}); });
  EXPECT_NE(error.find("annotations.json"), std::string::npos) << error;
}

// The landmark correction page's routes, on a synthetic review folder.
class LandmarkServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    review_ = testing::WriteFixtureReview(dir_.path());
    server_ = std::make_unique<AnnotationServer>(dir_.path(), AnnotationServerOptions{.port = 0});
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Serve(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
  }
  void TearDown() override {
    server_->Stop();
    thread_.join();
  }
  int Post(const std::string& body) {
    const auto reply = client_->Post("/api/landmarks", body, "application/json");
    return reply ? reply->status : -1;
  }
  // frame-002's tracked landmarks with landmark 57 (the lower lip's middle) moved down by dy.
  json MovedPoints(double dy) {
    json points = json::array();
    for (int k = 0; k < kLandmarkCount; ++k) {
      const Point2 p = review_.items[1].tracked[k];
      points.push_back({p.x, p.y + (k == landmark::kLowerLipBottom ? dy : 0.0)});
    }
    return points;
  }

  avp::testing::TempDir dir_;
  personal::LandmarkReview review_;
  std::unique_ptr<AnnotationServer> server_;
  int port_ = 0;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(LandmarkServerTest, ServesTheLandmarkPageTheReviewAndItsFrames) {
  EXPECT_EQ(server_->kind(), FolderKind::kLandmarkReview);
  const auto page = client_->Get("/");
  ASSERT_TRUE(page && page->status == 200);
  EXPECT_NE(page->body.find("/api/review"), std::string::npos);
  const auto reply = client_->Get("/api/review");
  ASSERT_TRUE(reply && reply->status == 200);
  const json j = json::parse(reply->body);
  EXPECT_EQ(j["total"], 3);
  EXPECT_EQ(j["reviewed"], 0);
  EXPECT_EQ(j["items"][1]["reason"], "model residual");
  EXPECT_EQ(j["items"][1]["tracked"].size(), 68u);
  EXPECT_TRUE(j["items"][1]["decision"].is_null());
  const auto frame = client_->Get("/frames/frame-002.png");
  ASSERT_TRUE(frame && frame->status == 200);
  EXPECT_EQ(frame->body, ReadFile(dir_ / "frames/frame-002.png"));
  EXPECT_EQ(client_->Get("/frames/frame-009.png")->status, 404);
  EXPECT_EQ(client_->Get("/frames/..%2Flandmark_review.json")->status, 404);
  EXPECT_EQ(client_->Get("/landmark_review.json")->status, 404);
  // The other page's routes are not there.
  EXPECT_EQ(client_->Get("/api/selection")->status, 404);
}

TEST_F(LandmarkServerTest, SavesDecisionsIntoTheCorrectionsFile) {
  ASSERT_EQ(Post(json{{"frame-002", {{"decision", "corrected"}, {"points", MovedPoints(4.5)}}},
                      {"frame-003", {{"decision", "rejected"}}}}
                     .dump()),
            200);
  ASSERT_EQ(Post(R"({"frame-001": {"decision": "accepted"}})"), 200);
  const personal::LandmarkCorrections saved =
      personal::ReadLandmarkCorrections(dir_.path(), review_);
  ASSERT_EQ(saved.items.size(), 3u);
  const personal::Correction& c = saved.items.at("frame-002");
  EXPECT_EQ(c.decision, personal::ReviewDecision::kCorrected);
  const int lip = landmark::kLowerLipBottom, beside = lip - 1;
  EXPECT_NEAR(c.points[lip].y, review_.items[1].tracked[lip].y + 4.5, 0.01);
  EXPECT_NEAR(c.points[beside].y, review_.items[1].tracked[beside].y, 0.01);
  EXPECT_EQ(saved.items.at("frame-003").decision, personal::ReviewDecision::kRejected);
  EXPECT_EQ(saved.items.at("frame-001").decision, personal::ReviewDecision::kAccepted);
  EXPECT_EQ(server_->Progress(), "3 of 3 frames reviewed (1 corrected, 1 accepted, 1 rejected)");
  // Undecided again.
  ASSERT_EQ(Post(R"({"frame-003": null})"), 200);
  EXPECT_EQ(personal::ReadLandmarkCorrections(dir_.path(), review_).items.count("frame-003"), 0u);
}

TEST_F(LandmarkServerTest, BadDecisionsAre400AndLeaveTheFileAlone) {
  ASSERT_EQ(Post(R"({"frame-001": {"decision": "accepted"}})"), 200);
  const std::string before = ReadFile(dir_ / "landmark_corrections.json");
  const auto reply = client_->Post("/api/landmarks", R"({"frame-077": {"decision": "accepted"}})",
                                   "application/json");
  ASSERT_TRUE(reply && reply->status == 400);
  EXPECT_EQ(json::parse(reply->body)["error"], "item 'frame-077': not in this review");
  EXPECT_EQ(Post(R"({"frame-002": {"decision": "maybe"}})"), 400);
  EXPECT_EQ(Post(R"({"frame-002": {"decision": "corrected"}})"), 400);
  EXPECT_EQ(
      Post(json{{"frame-002", {{"decision", "corrected"}, {"points", MovedPoints(900)}}}}.dump()),
      400);
  // All or nothing: a good decision beside a bad one is not saved either.
  EXPECT_EQ(Post(R"({"frame-002": {"decision": "rejected"}, "frame-003": {"decision": "?"}})"),
            400);
  EXPECT_EQ(Post("[]"), 400);
  EXPECT_EQ(
      client_->Post("/api/landmarks", R"({"frame-002": {"decision": "rejected"}})", "text/plain")
          ->status,
      415);
  EXPECT_EQ(ReadFile(dir_ / "landmark_corrections.json"), before);
}

TEST(AnnotationServer, RefusesCorrectionsOfAnotherReview) {
  avp::testing::TempDir dir;
  personal::LandmarkReview review = testing::WriteFixtureReview(dir.path());
  personal::WriteLandmarkCorrections(dir.path(), review, {review.digest, {}});
  review.items.pop_back();
  personal::WriteLandmarkReview(dir.path(), &review);
  const std::string error = avp::testing::ErrorOf([&] { AnnotationServer(dir.path(), {}); });
  EXPECT_NE(error.find("belongs to another review"), std::string::npos) << error;
}

TEST(AnnotationServerOptions, CheckNamesTheBadOption) {
  EXPECT_EQ(AnnotationServerOptions{}.Check(), "");
  EXPECT_NE(AnnotationServerOptions{.port = 70000}.Check(), "");
  EXPECT_NE(AnnotationServerOptions{.backend = "vulkan"}.Check(), "");
}

}  // namespace
}  // namespace avp::annotate
