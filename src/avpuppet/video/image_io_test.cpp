#include "avpuppet/video/image_io.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "avpuppet/video/test_support.h"

namespace avp::video {
namespace {

namespace fs = std::filesystem;
using test_support::Pattern;
using test_support::Pixels;
using test_support::TempDir;

std::string ErrorOf(const fs::path& path) {
  try {
    LoadImage(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ImageIoTest, PngRoundTripIsExact) {
  TempDir dir;
  const Image image = Pattern(37, 21, 3);  // odd sizes catch stride mistakes
  const fs::path path = dir.path() / "a.png";
  SaveImage(path, image);
  const Image loaded = LoadImage(path);
  EXPECT_EQ(loaded.width(), 37);
  EXPECT_EQ(loaded.height(), 21);
  EXPECT_EQ(loaded.channels(), 3);
  EXPECT_EQ(Pixels(loaded), Pixels(image));
  // Only the final file remains: the temporary name was renamed away.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(ImageIoTest, JpegRoundTripIsClose) {
  TempDir dir;
  const Image image = Pattern(64, 48, 1);
  const fs::path path = dir.path() / "b.JPG";
  SaveImage(path, image);
  const Image loaded = LoadImage(path);
  ASSERT_EQ(loaded.width(), 64);
  ASSERT_EQ(loaded.height(), 48);
  double error = 0;
  for (std::size_t i = 0; i < Pixels(image).size(); ++i) {
    error += std::abs(int(image.data()[i]) - int(loaded.data()[i]));
  }
  EXPECT_LT(error / static_cast<double>(Pixels(image).size()), 4.0);
}

TEST(ImageIoTest, GreyImagesLoadAsBgr) {
  TempDir dir;
  Image grey(10, 5, 1);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 10; ++x) grey.row(y)[x] = static_cast<std::uint8_t>(20 * x + y);
  SaveImage(dir.path() / "g.png", grey);
  const Image loaded = LoadImage(dir.path() / "g.png");
  ASSERT_EQ(loaded.channels(), 3);
  EXPECT_EQ(loaded.row(2)[3 * 4 + 0], grey.row(2)[4]);
  EXPECT_EQ(loaded.row(2)[3 * 4 + 2], grey.row(2)[4]);
}

TEST(ImageIoTest, ErrorsNameTheFile) {
  TempDir dir;
  const fs::path missing = dir.path() / "missing.png";
  EXPECT_EQ(ErrorOf(missing), "no such file: " + missing.string());
  const fs::path junk = dir.path() / "junk.jpg";
  std::ofstream(junk) << "not a jpeg";
  EXPECT_EQ(ErrorOf(junk), "cannot decode image: " + junk.string());
  EXPECT_NE(ErrorOf(dir.path()).find("not a file"), std::string::npos);
}

TEST(ImageIoTest, SaveRejectsBadInput) {
  TempDir dir;
  EXPECT_THROW(SaveImage(dir.path() / "x.png", Image()), std::runtime_error);
  EXPECT_THROW(SaveImage(dir.path() / "x.txt", Pattern(4, 4, 0)), std::runtime_error);
  EXPECT_THROW(SaveImage(dir.path() / "no_such_dir" / "x.png", Pattern(4, 4, 0)),
               std::runtime_error);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0);
}

TEST(ImageIoTest, IsImageFile) {
  for (const char* name : {"a.jpg", "a.JPEG", "a.png", "a.ppm", "a.pgm", "a.bmp", "a.tif", "a.TIFF",
                           "a.webp", "dir.v2/x.Png"}) {
    EXPECT_TRUE(IsImageFile(name)) << name;
  }
  for (const char* name : {"a.pts", "a.mp4", "png", "a.png.txt", "", "a."}) {
    EXPECT_FALSE(IsImageFile(name)) << name;
  }
}

}  // namespace
}  // namespace avp::video
