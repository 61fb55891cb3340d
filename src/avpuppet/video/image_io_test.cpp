#include "avpuppet/video/image_io.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "avpuppet/video/ffprobe.h"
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

// Variants made from one PNG by the ffmpeg program, read as cv::imread(IMREAD_COLOR) reads
// them: alpha dropped (not blended), 16 bits cut to 8, grey expanded to three equal channels.
TEST(ImageIoTest, PngVariantsLoadAsBgr) {
  TempDir dir;
  const Image image = Pattern(37, 21, 3);
  const fs::path png = dir.path() / "a.png";
  SaveImage(png, image);
  auto convert = [&](const std::string& name, std::vector<std::string> filter) {
    const fs::path out = dir.path() / name;
    std::vector<std::string> args = {"-i", png.string()};
    args.insert(args.end(), filter.begin(), filter.end());
    args.push_back(out.string());
    test_support::Ffmpeg(args);
    return LoadImage(out);
  };
  const Image alpha =
      convert("alpha.png", {"-vf", "format=rgba,colorchannelmixer=aa=0.3", "-pix_fmt", "rgba"});
  EXPECT_EQ(Pixels(alpha), Pixels(image));
  // 16 bits per channel: the high byte of each (as ffmpeg itself decodes the file).
  for (const char* format : {"rgb48be", "rgba64be"}) {
    const std::string name = std::string("deep_") + format + ".png";
    const Image deep = convert(name, {"-pix_fmt", format});
    const ProgramResult raw =
        RunProgram({"ffmpeg", "-nostdin", "-v", "error", "-i", (dir.path() / name).string(), "-f",
                    "rawvideo", "-pix_fmt", "rgba64be", "pipe:1"});
    ASSERT_EQ(raw.status, 0) << raw.last_error_line;
    ASSERT_EQ(raw.out.size(), Pixels(deep).size() / 3 * 8) << format;
    std::vector<std::uint8_t> expected;
    for (std::size_t i = 0; i < raw.out.size(); i += 8) {  // RRGGBBAA, big-endian
      for (const std::size_t c : {4, 2, 0}) expected.push_back(std::uint8_t(raw.out[i + c]));
    }
    EXPECT_EQ(Pixels(deep), expected) << format;
  }
  EXPECT_EQ(Pixels(convert("a.bmp", {})), Pixels(image));
  EXPECT_EQ(Pixels(convert("a.ppm", {})), Pixels(image));

  const Image grey = convert("grey.png", {"-pix_fmt", "gray"});
  ASSERT_EQ(grey.channels(), 3);
  ASSERT_EQ(grey.width(), 37);
  for (int y = 0; y < grey.height(); ++y) {
    for (int x = 0; x < grey.width(); ++x) {
      const std::uint8_t* p = grey.row(y) + 3 * x;
      ASSERT_TRUE(p[0] == p[1] && p[1] == p[2]) << x << ',' << y;
    }
  }
  EXPECT_EQ(Pixels(convert("grey_alpha.png", {"-pix_fmt", "ya8"})), Pixels(grey));
  const Image grey16 = convert("grey16.png", {"-pix_fmt", "gray16be"});
  ASSERT_EQ(Pixels(grey16).size(), Pixels(grey).size());
  for (std::size_t i = 0; i < Pixels(grey).size(); ++i) {
    ASSERT_LE(std::abs(int(grey16.data()[i]) - int(grey.data()[i])), 1) << i;
  }
  const Image palette = convert("palette.png", {"-pix_fmt", "pal8"});
  EXPECT_EQ(palette.channels(), 3);
  EXPECT_EQ(palette.width(), 37);
}

// A JPEG whose EXIF orientation is 6 (the camera was turned): loaded turned a quarter clockwise.
TEST(ImageIoTest, JpegExifOrientationIsApplied) {
  TempDir dir;
  const fs::path plain = dir.path() / "plain.jpg";
  SaveImage(plain, Pattern(40, 20, 1));
  std::ifstream in(plain, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // APP1 "Exif\0\0", a little-endian TIFF header and one IFD entry: orientation (0x0112) = 6.
  const std::string exif("Exif\0\0II*\0\x08\0\0\0\x01\0\x12\x01\x03\0\x01\0\0\0\x06\0\0\0\0\0\0\0",
                         6 + 8 + 2 + 12 + 4);
  const std::string app1 = std::string("\xff\xe1") + char(0) + char(exif.size() + 2) + exif;
  const fs::path turned_path = dir.path() / "turned.jpg";
  std::ofstream(turned_path, std::ios::binary) << bytes.substr(0, 2) + app1 + bytes.substr(2);

  const Image upright = LoadImage(plain);
  const Image turned = LoadImage(turned_path);
  ASSERT_EQ(turned.width(), 20);
  ASSERT_EQ(turned.height(), 40);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 20; ++x) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(turned.row(y)[3 * x + c], upright.row(19 - x)[3 * y + c]) << x << ',' << y;
      }
    }
  }
}

TEST(ImageIoTest, DecodeAndEncodeInMemory) {
  const Image image = Pattern(9, 7, 2);
  EXPECT_EQ(Pixels(DecodeImage(EncodePng(image), "memory")), Pixels(image));
  try {
    DecodeImage("GIF89a", "x.gif");
    FAIL() << "decoded a GIF header";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot decode image: x.gif");
  }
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
