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
