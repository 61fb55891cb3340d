// The round trip on real GRID clips with the default avatar (the ICT face): the render is
// tracked in every frame, its mouth opens and closes with the speaker's, it closes at the
// speaker's b/p/m closures and is shut in the leading silence as the speaker is; the contact
// sheet and per-clip CSVs are written.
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
  // Lips, jaw and lids move with the speaker's, without delay.
  EXPECT_GT(report.opening.r, 0.65);
  EXPECT_EQ(report.opening.best_lag, 0);
  EXPECT_GT(report.jaw.r, 0.7);
  EXPECT_GT(report.eyelid.r, 0.8);
  // Where the speaker's lips meet the avatar's do; in the leading silence it is shut as they are.
  ASSERT_GE(report.closures.speaker_closed, 3);
  EXPECT_GE(report.closures.HitRate(), 0.8);
  EXPECT_NEAR(report.silence_avatar, report.silence_speaker, 0.2);
  // One speaker | avatar pair per closure, three to a row.
  const Image sheet = video::LoadImage(options.sheet);
  EXPECT_EQ(sheet.width(), 3 * (2 * 144 + 8));
  EXPECT_GE(sheet.height(), 18 + (report.closures.speaker_closed + 2) / 3 * (96 + 18));
}

}  // namespace
}  // namespace avp::transfer
