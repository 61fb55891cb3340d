// The round trip on real GRID clips with the default avatar (the ICT face): the render is
// tracked in every frame, its mouth opens and closes with the speaker's, it closes at the
// speaker's b/p/m closures and is shut in the leading silence as the speaker is; the contact
// sheet is written. The landmark retargeting is what makes the mouth's width follow.
#include <gtest/gtest.h>

#include <cstdio>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/transfer/transfer_eval.h"
#include "avpuppet/video/image_io.h"

namespace avp::transfer {
namespace {

namespace fs = std::filesystem;

std::vector<TransferClip> Clips() {
  const auto data = FindDataDir();
  std::vector<TransferClip> clips;
  if (!data || !puppet::DefaultAvatarFile()) return clips;
  for (const char* name : {"bbaf2n", "pbbp2n", "lgbm5a"}) {
    const fs::path video = *data / "grid/s1" / (std::string(name) + ".mpg");
    if (!fs::exists(video)) return {};
    clips.push_back({video, fs::path(video).replace_extension(".align")});
  }
  return clips;
}

TEST(EvaluateTransfer, TheIctAvatarsMouthFollowsTheSpeakersOnGridClips) {
  const std::vector<TransferClip> clips = Clips();
  if (clips.empty()) {
    if (DataRequired()) FAIL() << "grid/s1 clips or avatars/ict-face not found";
    GTEST_SKIP() << "shared data (grid/s1, avatars/ict-face) not found";
  }
  testing::TempDir dir;
  TransferOptions options;
  options.render.avatar = puppet::ChooseAvatar("");
  options.sheet = dir / "sheet.png";
  options.keep_renders = dir.path();
  const TransferReport report = EvaluateTransfer(clips, options);
  std::fputs(FormatTransferReport(report).c_str(), stdout);
  ASSERT_EQ(report.clips.size(), 3u);
  for (const ClipTransfer& c : report.clips) {
    EXPECT_EQ(c.speaker.size(), 75u) << c.name;
    EXPECT_EQ(c.faces_both, 75) << c.name;
    EXPECT_TRUE(fs::exists(dir / (c.name + "-avatar.mp4"))) << c.name;
  }
  // Issue 16's targets where three clips can show them: lips (r >= 0.9) and width (>= 0.7) move
  // with the speaker's, without delay; the jaw and lids too.
  EXPECT_GT(report.opening.r, 0.9);
  EXPECT_EQ(report.opening.best_lag, 0);
  EXPECT_GT(report.width.r, 0.7);
  EXPECT_GT(report.jaw.r, 0.8);
  EXPECT_GT(report.eyelid.r, 0.9);
  // Where the speaker's lips meet the avatar's do (>= 90 %); in the leading silence it is as
  // shut as they are (within 0.05).
  ASSERT_GE(report.closures.speaker_closed, 3);
  EXPECT_GE(report.closures.HitRate(), 0.9);
  EXPECT_NEAR(report.silence_avatar, report.silence_speaker, 0.05);
  // Judged by the pixels between the lips (which see a pressed /b/ shut where the tracked points
  // stay apart), the avatar's lips meet where the speaker's do.
  ASSERT_GE(report.pixel_closures.speaker_closed, 3);
  EXPECT_GE(report.pixel_closures.HitRate(), 0.9);
  // The hand gains in place of the landmark retargeting lose most of the mouth's width and some of
  // its opening.
  TransferOptions gains = options;
  gains.render.mapping.landmark_retarget = false;
  gains.sheet.clear();
  gains.keep_renders.clear();
  const TransferReport by_gains = EvaluateTransfer(clips, gains);
  std::printf("with the gains: opening r = %.3f, width r = %.3f\n", by_gains.opening.r,
              by_gains.width.r);
  EXPECT_GT(report.width.r, by_gains.width.r + 0.2);
  EXPECT_GT(report.opening.r, by_gains.opening.r);
  // One speaker | avatar pair per closure frame (two words closing on one frame share it), three
  // to a row.
  std::size_t pictures = 0;
  for (const ClipTransfer& c : report.clips) pictures += c.closure_frames.size();
  ASSERT_GT(pictures, 0u);
  const Image sheet = video::LoadImage(options.sheet);
  EXPECT_EQ(sheet.width(), 3 * (2 * 144 + 8));
  EXPECT_EQ(sheet.height(), 18 + static_cast<int>((pictures + 2) / 3) * (96 + 18));
}

}  // namespace
}  // namespace avp::transfer
