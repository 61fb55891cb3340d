#include "avpuppet/pipeline/params_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/pipeline/testing/synthetic_inputs.h"

namespace avp::pipeline {
namespace {

namespace fs = std::filesystem;
using articulatory::ParamsRecord;
using articulatory::testing::SyntheticSequence;
using testing::KnownTracker;
using testing::SyntheticVideo;
using testing::WriteLandmarkCsv;

SyntheticVideo WriteVideo(const avp::testing::TempDir& dir, int frames) {
  return testing::WriteSyntheticVideo(
      dir / "video", SyntheticSequence({.frames = frames, .seed = 7}), {30, 31, 32});
}

void ExpectSameRecords(const std::vector<ParamsRecord>& a, const std::vector<ParamsRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_DOUBLE_EQ(a[i].timestamp_s, b[i].timestamp_s);
    ASSERT_EQ(a[i].success, b[i].success);
    if (!a[i].success) continue;
    for (std::size_t k = 0; k < a[i].parameters.size(); ++k)
      EXPECT_DOUBLE_EQ(a[i].parameters[k], b[i].parameters[k]);
    EXPECT_DOUBLE_EQ(a[i].pose.tx_mm, b[i].pose.tx_mm);
    EXPECT_DOUBLE_EQ(a[i].pose.tz_mm, b[i].pose.tz_mm);
    EXPECT_DOUBLE_EQ(a[i].eyelid.left, b[i].eyelid.left);
    EXPECT_DOUBLE_EQ(a[i].tongue.jh, b[i].tongue.jh);
    EXPECT_DOUBLE_EQ(a[i].fit_error, b[i].fit_error);
    EXPECT_EQ(a[i].landmarks, b[i].landmarks);
  }
}

TEST(ParamsPipeline, BatchAndStreamingGiveTheSameRecords) {
  avp::testing::TempDir dir;
  const SyntheticVideo video = WriteVideo(dir, 120);
  auto tracker = KnownTracker(video);

  const ParamsTrack calibrated = ParamsForInput(video.folder.string(), {}, tracker.get());
  EXPECT_TRUE(calibrated.calibrated);
  ASSERT_EQ(calibrated.track.size(), video.frames.size());
  EXPECT_EQ(calibrated.faces, 120 - 3);
  for (std::size_t i = 0; i < calibrated.track.size(); ++i)
    EXPECT_EQ(calibrated.track[i].success, !video.faceless.count(int(i))) << "frame " << i;

  ParamsOptions options;
  options.model = &calibrated.model;
  const ParamsTrack batch = ParamsForInput(video.folder.string(), options, tracker.get());
  EXPECT_FALSE(batch.calibrated);
  ExpectSameRecords(batch.track, calibrated.track);

  ParamsStream stream(video.folder.string(), options, *tracker);
  EXPECT_EQ(stream.Info().width, 160);
  std::vector<ParamsRecord> streamed;
  const StreamSummary summary = stream.Run([&](const Frame& frame, const ParamsRecord& r) {
    EXPECT_EQ(frame.index, r.frame);
    streamed.push_back(r);
    return true;
  });
  EXPECT_EQ(summary.frames, 120);
  EXPECT_EQ(summary.faces, 117);
  EXPECT_FALSE(summary.stopped);
  ExpectSameRecords(streamed, batch.track);
}

TEST(ParamsPipeline, StreamingStopsWhenTheCallbackSaysSo) {
  avp::testing::TempDir dir;
  const SyntheticVideo video = WriteVideo(dir, 40);
  auto tracker = KnownTracker(video);
  const articulatory::ArticulatoryModel model =
      ParamsForInput(video.folder.string(), {}, tracker.get()).model;
  ParamsStream stream(video.folder.string(), {.model = &model}, *tracker);
  int seen = 0;
  const StreamSummary summary =
      stream.Run([&](const Frame&, const ParamsRecord&) { return ++seen < 10; });
  EXPECT_EQ(seen, 10);
  EXPECT_EQ(summary.frames, 10);
  EXPECT_TRUE(summary.stopped);
}

// A landmark table: no tracker, the model calibrated on the table itself.
TEST(ParamsPipeline, CalibratesOnALandmarkTable) {
  avp::testing::TempDir dir;
  const auto frames = SyntheticSequence({.frames = 400, .seed = 3});
  const fs::path csv = WriteLandmarkCsv(dir / "speaker.csv", frames);

  const ParamsTrack out = ParamsForInput(csv.string(), {}, nullptr);
  EXPECT_TRUE(out.calibrated);
  EXPECT_EQ(out.model.provenance.speaker, "speaker");
  ASSERT_EQ(out.track.size(), frames.size());
  EXPECT_EQ(out.faces, 400);
  // jaw1 follows the true jaw: the most open quarter of the frames against the most closed.
  std::vector<std::size_t> order(frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frames[a].truth.jaw_drop < frames[b].truth.jaw_drop;
  });
  double closed = 0, open = 0;
  const std::size_t quarter = order.size() / 4;
  for (std::size_t k = 0; k < quarter; ++k) {
    closed += out.track[order[k]].parameters[articulatory::kJaw1] / double(quarter);
    open +=
        out.track[order[order.size() - 1 - k]].parameters[articulatory::kJaw1] / double(quarter);
  }
  EXPECT_GT(open - closed, 1.5);  // SD units
  for (const ParamsRecord& r : out.track) EXPECT_LT(r.fit_error, 1.0);

  // The given model, a tight bound and the camera of the video the table came from.
  ParamsOptions options;
  options.model = &out.model;
  options.fit.bound = 0.5;
  options.camera = articulatory::Camera::ForImage(720, 576);
  const ParamsTrack bounded = ParamsForInput(csv.string(), options, nullptr);
  EXPECT_FALSE(bounded.calibrated);
  for (const ParamsRecord& r : bounded.track)
    for (std::size_t k = 0; k < articulatory::kParameterCount; ++k)
      EXPECT_LE(std::abs(r.parameters[k]), 0.5 + 1e-9);
  // The principal point moved from the track's mean head position to the image centre.
  EXPECT_GT(std::abs(bounded.track[0].pose.tx_mm - out.track[0].pose.tx_mm), 1.0);
}

// The track's table with its sidecar (what `avpuppet track` writes) gives the pose its video
// gives; without the sidecar the frame size is unknown, unless it is given.
TEST(ParamsPipeline, ALandmarkTableWithItsSidecarGivesItsVideosPose) {
  avp::testing::TempDir dir;
  const SyntheticVideo video = WriteVideo(dir, 60);
  auto tracker = KnownTracker(video);
  const ParamsTrack from_video = ParamsForInput(video.folder.string(), {}, tracker.get());
  EXPECT_EQ(from_video.camera.origin, articulatory::CameraOrigin::kVideo);
  ParamsOptions options;
  options.model = &from_video.model;
  const fs::path csv = dir / "track.csv";
  io::WriteLandmarkCsv(
      csv, from_video.input.records,
      TrackMetadataFor("video", *from_video.input.stream, from_video.input.records));

  const auto expect_video_pose = [&](const ParamsTrack& p, double tolerance_mm) {
    ASSERT_EQ(p.track.size(), from_video.track.size());
    for (std::size_t i = 0; i < p.track.size(); ++i) {
      if (!p.track[i].success) continue;
      const articulatory::HeadPose &a = p.track[i].pose, &b = from_video.track[i].pose;
      EXPECT_NEAR(a.tx_mm, b.tx_mm, tolerance_mm) << "frame " << i;
      EXPECT_NEAR(a.ty_mm, b.ty_mm, tolerance_mm) << "frame " << i;
      EXPECT_NEAR(a.tz_mm, b.tz_mm, tolerance_mm) << "frame " << i;
      EXPECT_NEAR(a.ry_rad, b.ry_rad, 1e-4) << "frame " << i;
    }
  };
  // The table's landmarks are rounded to 0.001 px.
  const ParamsTrack with_sidecar = ParamsForInput(csv.string(), options, nullptr);
  EXPECT_EQ(with_sidecar.camera.origin, articulatory::CameraOrigin::kSidecar);
  EXPECT_NEAR(with_sidecar.camera.camera.focal_px, from_video.camera.camera.focal_px, 1e-9);
  expect_video_pose(with_sidecar, 0.05);

  options.image_size = articulatory::ImageSize{160, 120};
  const ParamsTrack sized = ParamsForInput(csv.string(), options, nullptr);
  EXPECT_EQ(sized.camera.origin, articulatory::CameraOrigin::kImageSize);
  expect_video_pose(sized, 0.05);

  options.image_size.reset();
  fs::remove(io::SidecarPath(csv));
  const ParamsTrack bare = ParamsForInput(csv.string(), options, nullptr);
  EXPECT_EQ(bare.camera.origin, articulatory::CameraOrigin::kTrackMean);
  EXPECT_NEAR(bare.camera.camera.focal_px, from_video.camera.camera.focal_px, 0.01)
      << "the focal length still comes from the first face";
}

TEST(ParamsPipeline, RefusesWhatItCannotDo) {
  avp::testing::TempDir dir;
  const fs::path csv = WriteLandmarkCsv(dir / "s.csv", SyntheticSequence({.frames = 50}));
  appearance::AppearanceModel looks;
  EXPECT_THROW(ParamsForInput(csv.string(), {.appearance = &looks}, nullptr),
               std::invalid_argument);
  EXPECT_THROW(ParamsForInput(csv.string(), {.resample_fps = -1.0}, nullptr),
               std::invalid_argument);
  const SyntheticVideo video = WriteVideo(dir, 30);
  EXPECT_THROW(ParamsForInput(video.folder.string(), {}, nullptr), std::invalid_argument);
  auto tracker = KnownTracker(video);
  EXPECT_THROW(ParamsStream(video.folder.string(), {}, *tracker), std::invalid_argument);
}

TEST(ParamsPipeline, NoFaceAnywhereIsAnError) {
  avp::testing::TempDir dir;
  io::LandmarkCsvWriter writer(dir / "empty.csv");
  for (int i = 0; i < 5; ++i) writer.Write(TrackRecord{.frame = i});
  writer.Commit();
  try {
    ParamsForInput((dir / "empty.csv").string(), {}, nullptr);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no face in any frame of"), std::string::npos);
  }
}

}  // namespace
}  // namespace avp::pipeline
