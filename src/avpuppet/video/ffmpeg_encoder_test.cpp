#include "avpuppet/video/ffmpeg_encoder.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "avpuppet/video/child_process.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/test_support.h"

namespace avp::video {
namespace {

namespace fs = std::filesystem;
using test_support::Pattern;
using test_support::TempDir;

// One second of a 440 Hz tone, MPEG audio (as GRID's clips have).
fs::path OneSecondOfSound(const TempDir& dir) {
  const fs::path sound = dir / "tone.mp2";
  const std::string command =
      "ffmpeg -nostdin -v error -f lavfi -i sine=frequency=440:duration=1 "
      "-c:a mp2 '" +
      sound.string() + "'";
  if (std::system(command.c_str()) != 0) throw std::runtime_error("ffmpeg could not make a tone");
  return sound;
}

EncoderOptions Small(const fs::path& sound) {
  EncoderOptions o;
  o.width = 64;
  o.height = 48;
  o.fps = 25;
  o.audio = sound;
  o.audio_codec = "mp2";
  return o;
}

// A sound shorter than the video: padded, every frame kept.
TEST(FfmpegEncoder, PadsASoundThatEndsBeforeTheVideo) {
  TempDir dir;
  EncoderOptions o = Small(OneSecondOfSound(dir));
  o.pad_audio = true;
  const fs::path out = dir / "padded.mp4";
  {
    FfmpegEncoder encoder(out, o);
    for (int i = 0; i < 75; ++i) encoder.Write(Pattern(64, 48, i));
    encoder.Commit();
  }
  const std::optional<AudioStream> sound = ProbeAudio(out);
  ASSERT_TRUE(sound);
  EXPECT_EQ(sound->codec, "aac");
  EXPECT_NEAR(sound->duration_s, 3.0, 0.1);
  EXPECT_NEAR(ProbeVideoDuration(out), 3.0, 0.05);
}

// Without padding the sound's end ends ffmpeg (exit status 0): the write fails with a reason,
// and no file is left, neither the output nor its temporary.
TEST(FfmpegEncoder, ASoundThatEndsTheStreamLeavesNoFile) {
  TempDir dir;
  const fs::path sound = OneSecondOfSound(dir);
  const fs::path out = dir / "cut.mp4";
  std::string error;
  {
    FfmpegEncoder encoder(out, Small(sound));
    try {
      for (int i = 0; i < 2500; ++i) encoder.Write(Pattern(64, 48, i));
      encoder.Commit();
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find("the audio ended before the video"), std::string::npos) << error;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    ++files;
    EXPECT_EQ(entry.path(), sound) << "left behind";
  }
  EXPECT_EQ(files, 1);
}

// The output's name chooses the container; a name of one it does not write is refused before
// anything is written.
TEST(FfmpegEncoder, WritesTheContainerTheNameAsksFor) {
  TempDir dir;
  const fs::path sound = OneSecondOfSound(dir);
  for (const auto& [name, format] : {std::pair{"a.mp4", "mov,mp4,m4a,3gp,3g2,mj2"},
                                     {"b.MOV", "mov,mp4,m4a,3gp,3g2,mj2"},
                                     {"c.mkv", "matroska,webm"}}) {
    const fs::path out = dir / name;
    {
      FfmpegEncoder encoder(out, Small(sound));
      for (int i = 0; i < 10; ++i) encoder.Write(Pattern(64, 48, i));
      encoder.Commit();
    }
    const ProgramResult probe = RunProgram({"ffprobe", "-v", "error", "-show_entries",
                                            "format=format_name:stream=codec_name", "-of",
                                            "default=nw=1:nk=1", out.string()});
    EXPECT_NE(probe.out.find(format), std::string::npos) << name << ": " << probe.out;
    EXPECT_NE(probe.out.find("h264"), std::string::npos) << name << ": " << probe.out;
  }
  // MOV and MP4 share ffmpeg's demuxer; the brand tells them apart.
  const ProgramResult brand =
      RunProgram({"ffprobe", "-v", "error", "-show_entries", "format_tags=major_brand", "-of",
                  "default=nw=1:nk=1", (dir / "b.MOV").string()});
  EXPECT_EQ(LastLine(brand.out), "qt  ");  // QuickTime's brand, padded to four characters
  for (const char* name : {"d.avi", "e.webm", "f"}) {
    EXPECT_THROW(FfmpegEncoder(dir / name, Small(sound)), std::invalid_argument) << name;
    EXPECT_FALSE(ContainerFor(dir / name).has_value());
  }
  EXPECT_EQ(CheckVideoOutputName(dir / "ok.m4v"), "");
  EXPECT_FALSE(fs::exists(dir / "d.avi"));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) files += entry.is_regular_file();
  EXPECT_EQ(files, 4);  // the tone and the three videos: no temporary left
}

}  // namespace
}  // namespace avp::video
