// Bad input to MakeStimuli: one-line errors naming the CSV line, and no output folder (nor a
// temporary one) left behind.
#include "avpuppet/stimuli/stimuli_job.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::stimuli {
namespace {

namespace fs = std::filesystem;
using avp::testing::ErrorOf;

class BadInput : public ::testing::Test {
 protected:
  avp::testing::TempDir dir;
  fs::path output = dir / "out";

  fs::path List(const std::string& text) {
    const fs::path path = dir / "list.csv";
    std::ofstream(path) << text;
    return path;
  }
  // The error of a run, after checking that it is one line and left nothing but `keep`.
  std::string Fails(const fs::path& list, std::set<std::string> keep = {}) {
    const std::string error = ErrorOf([&] { MakeStimuli(list, output, {}); });
    EXPECT_NE(error, "");
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    for (const auto& e : fs::directory_iterator(dir.path())) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == "list.csv" || name.ends_with(".mp4") || keep.count(name)) << name;
    }
    return error;
  }
};

TEST_F(BadInput, MissingVideo) {
  const std::string e = Fails(List("video,consonant,vowel,item\nnone.mp4,b,a,aba\n"));
  EXPECT_NE(e.find("list.csv:2: "), std::string::npos) << e;
  EXPECT_NE(e.find("none.mp4: no such file"), std::string::npos) << e;
}

TEST_F(BadInput, VideoWithoutSound) {
  video::EncoderOptions o;
  o.width = 64;
  o.height = 48;
  video::FfmpegEncoder encoder(dir / "silent.mp4", o);
  Image grey(64, 48, 3);
  for (int i = 0; i < 10; ++i) encoder.Write(grey);
  encoder.Commit();
  const std::string e = Fails(List("video,consonant,vowel,item\nsilent.mp4,b,a,aba\n"));
  EXPECT_NE(e.find("list.csv:2: "), std::string::npos) << e;
  EXPECT_NE(e.find("no audio"), std::string::npos) << e;
}

TEST_F(BadInput, MissingColumn) {
  const std::string e = Fails(List("video,consonant,item\na.mp4,b,aba\n"));
  EXPECT_NE(e.find("list.csv:1: missing column 'vowel'"), std::string::npos) << e;
}

TEST_F(BadInput, NonEmptyOutputFolder) {
  fs::create_directories(output);
  std::ofstream(output / "keep.txt") << "a person's file\n";
  const std::string e = Fails(List("video,consonant,vowel,item\na.mp4,b,a,aba\n"), {"out"});
  EXPECT_NE(e.find("not empty"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(output / "keep.txt"));
}

// A file whose sound starts 0.5 s after its pictures (a tone from 0.3 s to 0.8 s of the sound):
// onset and offset are on the video's clock, where the cut is made.
TEST(RecordingAudio, OnTheVideoClock) {
  avp::testing::TempDir dir;
  const fs::path file = dir / "late.mp4";
  const video::ProgramResult made = video::RunProgram(
      {"ffmpeg",
       "-nostdin",
       "-v",
       "error",
       "-f",
       "lavfi",
       "-i",
       "testsrc=size=64x48:rate=25:duration=2",
       "-itsoffset",
       "0.5",
       "-f",
       "lavfi",
       "-i",
       "aevalsrc='if(between(t,0.3,0.8),0.3*sin(2*PI*440*t),0.001*(random(0)-0.5))':s=44100:"
       "d=1.5",
       "-map",
       "0:v",
       "-map",
       "1:a",
       "-c:v",
       "libx264",
       "-c:a",
       "aac",
       "-shortest",
       file.string()});
  ASSERT_EQ(made.status, 0) << made.last_error_line;
  const RecordingAudio audio = AnalyseRecordingAudio(file);
  EXPECT_NEAR(audio.segmentation.onset_s, 0.8, 0.02);
  EXPECT_NEAR(audio.segmentation.offset_s, 1.3, 0.02);
  EXPECT_EQ(audio.track.start_s, 0.0);
  // The padded track has the tone at the same place.
  const auto at = [&](double t) {
    return double(std::fabs(audio.track.samples[std::size_t(t * 44100)]));
  };
  double before = 0.0, during = 0.0;
  for (double t = 0.70; t < 0.78; t += 0.001) before = std::max(before, at(t));
  for (double t = 0.82; t < 0.90; t += 0.001) during = std::max(during, at(t));
  EXPECT_LT(before, 0.01);
  EXPECT_GT(during, 0.2);
}

}  // namespace
}  // namespace avp::stimuli
