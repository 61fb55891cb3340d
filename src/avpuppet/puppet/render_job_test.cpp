// The render job's sound: a recording whose sound ends before its video (real recordings do)
// gives the whole video, the sound padded with silence, and says so.
#include "avpuppet/puppet/render_job.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::puppet {
namespace {

namespace fs = std::filesystem;

TEST(RenderJob, ASoundShorterThanTheVideoIsPaddedWithSilence) {
  testing::TempDir dir;
  const fs::path sound = dir / "tone.mp2";
  const std::string make =
      "ffmpeg -nostdin -v error -f lavfi -i sine=frequency=440:duration=1 "
      "-c:a mp2 '" +
      sound.string() + "'";
  ASSERT_EQ(std::system(make.c_str()), 0);
  RenderJobOptions options;  // the built-in head
  options.width = 160;
  options.height = 128;
  options.fps = 25;
  options.audio = sound;
  std::vector<FaceState> states(50);  // 2 s
  for (std::size_t i = 0; i < states.size(); ++i)
    states[i][Blendshape::kJawOpen] = 0.5 * static_cast<double>(i % 10) / 10;
  const fs::path out = dir / "avatar.mp4";
  const RenderJobResult result = RenderFaceStates(states, 0.0, out, options);
  EXPECT_EQ(result.frames, 50);
  EXPECT_TRUE(result.audio);
  EXPECT_NE(result.audio_notice.find("s before the video (1.0"), std::string::npos)
      << result.audio_notice;
  EXPECT_NE(result.audio_notice.find("of 2.00 s): padded with silence"), std::string::npos);
  EXPECT_NEAR(video::ProbeVideoDuration(out), 2.0, 0.05);
  const std::optional<video::AudioStream> audio = video::ProbeAudio(out);
  ASSERT_TRUE(audio);
  EXPECT_NEAR(audio->duration_s, 2.0, 0.1);
  // Only the output is left beside the sound.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2);
}

}  // namespace
}  // namespace avp::puppet
