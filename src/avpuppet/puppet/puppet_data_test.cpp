// The whole job on a GRID clip: track, calibrate, parameters, render, mux.
#include <gtest/gtest.h>

#include <cmath>

#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/puppet/render_job.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::puppet {
namespace {

namespace fs = std::filesystem;

TEST(Puppet, GridClipEndToEnd) {
  const auto data = FindDataDir();
  if (!data || !fs::exists(*data / "grid/s1/bbaf2n.mpg"))
    GTEST_SKIP() << "shared data (grid/s1) not found";
  const fs::path clip = *data / "grid/s1/bbaf2n.mpg";
  tracking::TrackVideoOptions video;
  const articulatory::LandmarkInput input = articulatory::LoadLandmarkInput(clip.string(), video);
  const auto model =
      articulatory::TrainModel(articulatory::SuccessfulShapes({input}), {.speaker = "s1"});
  const articulatory::Camera camera = articulatory::CameraFor(input, model).camera;
  std::vector<articulatory::ParamsRecord> track;
  for (const TrackRecord& r : input.records)
    track.push_back(articulatory::ComputeParams(model, r, camera, {}));

  // The built-in head's mouth follows the speaker's: lip gap of the posed mesh, driven as the
  // job drives it (face states, BuiltinHeadControls), against the speaker's tracked inner-lip
  // opening.
  const std::vector<FaceState> states = avatar::FaceStatesForTrack(track, {});
  avatar::Head head;
  std::vector<double> opening, gap;
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!track[i].success) continue;
    opening.push_back(articulatory::InnerLipOpening(
        articulatory::ToHeadFrame(track[i].landmarks, track[i].head_to_image)));
    gap.push_back(head.Measure(avatar::BuiltinHeadControls(states[i])).lip_gap_mm);
  }
  double mj = 0, mg = 0;
  for (std::size_t i = 0; i < opening.size(); ++i)
    mj += opening[i] / opening.size(), mg += gap[i] / gap.size();
  double sjg = 0, sjj = 0, sgg = 0;
  for (std::size_t i = 0; i < opening.size(); ++i) {
    sjg += (opening[i] - mj) * (gap[i] - mg);
    sjj += (opening[i] - mj) * (opening[i] - mj);
    sgg += (gap[i] - mg) * (gap[i] - mg);
  }
  const double correlation = sjg / std::sqrt(sjj * sgg);
  std::printf(
      "built-in head's lip gap vs the speaker's inner-lip opening: r = %.3f over %zu frames\n",
      correlation, opening.size());
  // Not 1: the closed-rest rule's dead zone shuts the lips over the lowest fifth of the range.
  EXPECT_GT(correlation, 0.8);

  testing::TempDir dir;
  RenderJobOptions options;  // the built-in head
  options.audio = clip;
  options.source = clip;
  options.side_by_side = true;
  const RenderJobResult result = RenderAvatarVideo(track, dir / "avatar.mp4", options);
  EXPECT_EQ(result.frames, 75);
  EXPECT_TRUE(result.audio);
  const video::ProgramResult probe =
      video::RunProgram({"ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                         "-show_entries", "stream=codec_name,width,height,nb_read_frames", "-of",
                         "csv=p=0", (dir / "avatar.mp4").string()});
  EXPECT_EQ(probe.out, "h264,1440,576,75\n");  // 360x288 scaled to 720x576 beside the avatar
  const auto audio = video::ProbeAudio(dir / "avatar.mp4");
  ASSERT_TRUE(audio);
  EXPECT_EQ(audio->codec, "aac");
  const double video_s = 75 / 25.0;
  // The source's own audio runs 2.95 s for 3.0 s of video; the mux pads it with silence to the
  // video's end, in sync from 0, and says nothing of 0.05 s.
  EXPECT_NEAR(audio->duration_s, video_s, 0.06);
  EXPECT_TRUE(result.audio_notice.empty()) << result.audio_notice;
  EXPECT_NEAR(video::ProbeVideoDuration(dir / "avatar.mp4"), video_s, 0.1);
  EXPECT_FALSE(fs::exists(dir / "avatar.partial.mp4"));
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    leftovers += e.path() != dir / "avatar.mp4";
  EXPECT_EQ(leftovers, 0);
}

}  // namespace
}  // namespace avp::puppet
