// Image folders and input errors; everything here is made in temporary folders.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "avpuppet/video/image_io.h"
#include "avpuppet/video/test_support.h"
#include "avpuppet/video/video_source.h"

namespace avp::video {
namespace {

namespace fs = std::filesystem;
using test_support::Pattern;
using test_support::Pixels;
using test_support::TempDir;

std::string OpenError(const SourceOptions& options) {
  try {
    VideoSource::Open(options);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

SourceOptions PathOptions(const fs::path& path) {
  SourceOptions options;
  options.path = path;
  return options;
}

TEST(ImageFolderTest, YieldsImagesInSortedOrder) {
  TempDir dir;
  // Written out of order; names chosen so that byte order != creation order.
  const char* names[] = {"frame_0002.png", "frame_0000.png", "frame_0010.png", "frame_0001.png"};
  const int phases[] = {2, 0, 10, 1};
  for (int i = 0; i < 4; ++i) SaveImage(dir.path() / names[i], Pattern(40, 30, phases[i]));
  std::ofstream(dir.path() / "notes.txt") << "ignored";
  std::ofstream(dir.path() / "frame_0000.pts") << "ignored";

  SourceOptions options = PathOptions(dir.path());
  options.folder_fps = 10;
  auto source = VideoSource::Open(options);  // kAuto: a folder is an image folder
  EXPECT_EQ(source->Info().width, 40);
  EXPECT_EQ(source->Info().height, 30);
  EXPECT_EQ(source->Info().frame_count, 4);
  EXPECT_DOUBLE_EQ(source->Info().native_fps, 10);
  EXPECT_DOUBLE_EQ(source->Info().output_fps, 10);
  Frame frame;
  const int expected_phase[] = {0, 1, 2, 10};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(source->Read(&frame));
    EXPECT_EQ(frame.index, i);
    EXPECT_DOUBLE_EQ(frame.timestamp_s, i / 10.0);
    EXPECT_EQ(Pixels(frame.image), Pixels(Pattern(40, 30, expected_phase[i]))) << i;
  }
  EXPECT_FALSE(source->Read(&frame));
}

TEST(ImageFolderTest, UndecodableImageIsSkippedKeepingTimestamps) {
  TempDir dir;
  SaveImage(dir.path() / "a.png", Pattern(8, 8, 0));
  std::ofstream(dir.path() / "b.png") << "broken";
  SaveImage(dir.path() / "c.png", Pattern(8, 8, 2));
  SourceOptions options = PathOptions(dir.path());
  options.kind = SourceOptions::Kind::kImageFolder;
  auto source = VideoSource::Open(options);
  Frame frame;
  ASSERT_TRUE(source->Read(&frame));
  ASSERT_TRUE(source->Read(&frame));
  EXPECT_EQ(frame.index, 1);
  EXPECT_DOUBLE_EQ(frame.timestamp_s, 2 / 25.0);  // c.png is the third file
  EXPECT_FALSE(source->Read(&frame));
}

TEST(ImageFolderTest, DifferingSizeIsAnErrorNamingTheFile) {
  TempDir dir;
  SaveImage(dir.path() / "a.png", Pattern(8, 8, 0));
  SaveImage(dir.path() / "b.png", Pattern(9, 8, 0));
  auto source = VideoSource::Open(PathOptions(dir.path()));
  Frame frame;
  ASSERT_TRUE(source->Read(&frame));
  try {
    source->Read(&frame);
    FAIL() << "expected a size error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "b.png").string()), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("9x8"), std::string::npos) << e.what();
  }
}

TEST(ImageFolderTest, FolderErrors) {
  TempDir dir;
  EXPECT_EQ(OpenError(PathOptions(dir.path())), "no images in folder: " + dir.path().string());
  std::ofstream(dir.path() / "a.txt") << "text";
  EXPECT_EQ(OpenError(PathOptions(dir.path())), "no images in folder: " + dir.path().string());
  std::ofstream(dir.path() / "b.jpg") << "broken";
  EXPECT_EQ(OpenError(PathOptions(dir.path())),
            "cannot decode any image in folder: " + dir.path().string());

  SourceOptions options = PathOptions(dir.path() / "missing");
  options.kind = SourceOptions::Kind::kImageFolder;
  EXPECT_EQ(OpenError(options), "no such folder: " + options.path.string());
  options.path = dir.path() / "a.txt";
  EXPECT_EQ(OpenError(options), "not a folder: " + options.path.string());
}

TEST(InputErrorTest, MissingFile) {
  const fs::path missing = "/nonexistent/clip.mp4";
  EXPECT_EQ(OpenError(PathOptions(missing)), "no such file: " + missing.string());
}

TEST(InputErrorTest, NonVideoFiles) {
  TempDir dir;
  const fs::path fake_mp4 = dir.path() / "fake.mp4";
  std::ofstream(fake_mp4) << "this is a text file, not a video\n";
  EXPECT_EQ(OpenError(PathOptions(fake_mp4)), "cannot decode video: " + fake_mp4.string());
  // FFmpeg would happily "decode" a .txt file as ANSI art.
  const fs::path text = dir.path() / "notes.txt";
  std::ofstream(text) << "line one\nline two\n";
  EXPECT_EQ(OpenError(PathOptions(text)).rfind("cannot decode video: " + text.string(), 0), 0u);
  const fs::path empty = dir.path() / "empty.mpg";
  std::ofstream{empty};
  EXPECT_EQ(OpenError(PathOptions(empty)).rfind("cannot decode video: " + empty.string(), 0), 0u);
  SourceOptions options = PathOptions(dir.path());
  options.kind = SourceOptions::Kind::kFile;
  EXPECT_EQ(OpenError(options), "not a file: " + dir.path().string());
}

// Real files made with the ffmpeg program: a cut-off MP4 (its index is at the end, so nothing
// can be read), a cut-off MPEG-1 stream (frames until the cut), and sound without pictures.
TEST(InputErrorTest, TruncatedAndSoundOnlyFiles) {
  TempDir dir;
  const fs::path mp4 = dir.path() / "clip.mp4", mpg = dir.path() / "clip.mpg";
  const fs::path wav = dir.path() / "tone.wav";
  test_support::Ffmpeg({"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:duration=2", "-c:v",
                        "libx264", "-pix_fmt", "yuv420p", mp4.string()});
  test_support::Ffmpeg({"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:duration=2", "-c:v",
                        "mpeg1video", "-f", "mpeg", mpg.string()});
  test_support::Ffmpeg({"-f", "lavfi", "-i", "sine=frequency=440:duration=1", wav.string()});

  auto full = VideoSource::Open(PathOptions(mpg));
  int full_frames = 0;
  for (Frame frame; full->Read(&frame);) ++full_frames;
  EXPECT_EQ(full_frames, 50);

  const fs::path cut_mp4 = dir.path() / "cut.mp4", cut_mpg = dir.path() / "cut.mpg";
  fs::copy_file(mp4, cut_mp4);
  fs::resize_file(cut_mp4, fs::file_size(mp4) / 2);
  EXPECT_EQ(OpenError(PathOptions(cut_mp4)), "cannot decode video: " + cut_mp4.string());
  fs::copy_file(mpg, cut_mpg);
  fs::resize_file(cut_mpg, fs::file_size(mpg) / 2);
  auto cut = VideoSource::Open(PathOptions(cut_mpg));
  int cut_frames = 0;
  for (Frame frame; cut->Read(&frame);) {
    EXPECT_EQ(frame.image.width(), 64);
    ++cut_frames;
  }
  EXPECT_GT(cut_frames, 5);
  EXPECT_LT(cut_frames, full_frames);

  EXPECT_EQ(OpenError(PathOptions(wav)),
            "cannot decode video: " + wav.string() + " (no video stream)");
}

// A display rotation in the container turns the frames the way the ffmpeg program shows them:
// rotation 90 (ffprobe's figure) is a quarter turn counterclockwise.
TEST(RotatedVideoTest, FramesAreTurnedUpright) {
  TempDir dir;
  const fs::path plain = dir.path() / "plain.mp4", rotated = dir.path() / "rotated.mp4";
  test_support::Ffmpeg({"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:duration=0.4", "-c:v",
                        "libx264", "-pix_fmt", "yuv420p", plain.string()});
  test_support::Ffmpeg(
      {"-i", plain.string(), "-c", "copy", "-metadata:s:v:0", "rotate=90", rotated.string()});
  auto a = VideoSource::Open(PathOptions(plain));
  auto b = VideoSource::Open(PathOptions(rotated));
  EXPECT_EQ(b->Info().width, 48);
  EXPECT_EQ(b->Info().height, 64);
  Frame upright, turned;
  int frames = 0;
  while (a->Read(&upright)) {
    ASSERT_TRUE(b->Read(&turned));
    ASSERT_EQ(turned.image.width(), 48);
    ASSERT_EQ(turned.image.height(), 64);
    int differing = 0;
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 48; ++x) {
        for (int c = 0; c < 3; ++c) {
          differing += turned.image.row(y)[3 * x + c] != upright.image.row(x)[3 * (63 - y) + c];
        }
      }
    }
    EXPECT_EQ(differing, 0) << "frame " << frames;
    ++frames;
  }
  EXPECT_EQ(frames, 10);
  EXPECT_FALSE(b->Read(&turned));
}

TEST(InputErrorTest, OptionsCheck) {
  SourceOptions options;
  EXPECT_NE(options.Check(), "");  // no path
  options.path = "x.mp4";
  EXPECT_EQ(options.Check(), "");
  options.resample_fps = -1;
  EXPECT_NE(options.Check(), "");
  EXPECT_EQ(OpenError(options), options.Check());
  options.resample_fps = 25;
  options.folder_fps = 0;
  EXPECT_NE(options.Check(), "");
  SourceOptions camera;
  camera.kind = SourceOptions::Kind::kCamera;
  EXPECT_EQ(camera.Check(), "");
  camera.camera_index = -1;
  EXPECT_NE(camera.Check(), "");
}

}  // namespace
}  // namespace avp::video
