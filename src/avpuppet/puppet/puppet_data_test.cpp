// The whole job on a GRID clip: track, calibrate, parameters, render, mux.
#include <gtest/gtest.h>

#include <cmath>

#include "avpuppet/articulatory/calibration.h"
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
  const articulatory::Camera camera = articulatory::CameraFor(input, model);
  std::vector<articulatory::ParamsRecord> track;
  for (const TrackRecord& r : input.records)
    track.push_back(articulatory::ComputeParams(model, r, camera, {}));

  // The avatar's mouth follows the speaker's jaw: lip gap of the posed mesh against jaw1.
  const std::vector<avatar::AvatarControls> controls = avatar::ControlsForTrack(track, {});
  avatar::Head head;
  std::vector<double> jaw, gap;
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!track[i].success) continue;
    jaw.push_back(track[i].parameters[articulatory::kJaw1]);
    gap.push_back(head.Measure(controls[i]).lip_gap_mm);
  }
  double mj = 0, mg = 0;
  for (std::size_t i = 0; i < jaw.size(); ++i) mj += jaw[i] / jaw.size(), mg += gap[i] / gap.size();
  double sjg = 0, sjj = 0, sgg = 0;
  for (std::size_t i = 0; i < jaw.size(); ++i) {
    sjg += (jaw[i] - mj) * (gap[i] - mg);
    sjj += (jaw[i] - mj) * (jaw[i] - mj);
    sgg += (gap[i] - mg) * (gap[i] - mg);
  }
  const double correlation = sjg / std::sqrt(sjj * sgg);
  std::printf("avatar lip gap vs jaw1: r = %.3f over %zu frames\n", correlation, jaw.size());
  // Not 1: lips2 (closing) also acts on the gap, as it does on the speaker's.
  EXPECT_GT(correlation, 0.8);

  testing::TempDir dir;
  RenderJobOptions options;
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
  // The source's own audio runs 2.95 s for 3.0 s of video; the mux keeps it, in sync from 0.
  EXPECT_NEAR(audio->duration_s, video::ProbeAudio(clip)->duration_s, 0.06);
  EXPECT_NEAR(video::ProbeVideoDuration(dir / "avatar.mp4"), video_s, 0.1);
  EXPECT_FALSE(fs::exists(dir / "avatar.partial.mp4"));
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    leftovers += e.path() != dir / "avatar.mp4";
  EXPECT_EQ(leftovers, 0);
}

}  // namespace
}  // namespace avp::puppet
