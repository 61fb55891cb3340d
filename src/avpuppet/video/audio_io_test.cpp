#include "avpuppet/video/audio_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/video/test_support.h"

namespace avp::video {
namespace {

using test_support::Ffmpeg;
using test_support::TempDir;

using test_support::ExpectDecodedLikeTheFfmpegProgram;
using test_support::ProbedStart;

void ExpectSameAsTheProgram(const std::filesystem::path& path, int sample_rate) {
  ExpectDecodedLikeTheFfmpegProgram(path);
  EXPECT_EQ(DecodeAudio(path)->sample_rate, sample_rate);
}

// Left and right differ, so the downmix is tested, not only the decoding.
const char* kStereo = "aevalsrc=0.6*sin(440*2*PI*t)|0.3*sin(1250*2*PI*t):s=44100:d=1.2";

TEST(DecodeAudio, StereoMp2InMpegPsLikeGridGivesTheProgramsMonoSamples) {
  TempDir dir;
  const auto clip = dir.path() / "clip.mpg";
  Ffmpeg({"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:d=1.2", "-f", "lavfi", "-i", kStereo,
          "-c:v", "mpeg1video", "-c:a", "mp2", "-f", "mpeg", clip.string()});
  ExpectSameAsTheProgram(clip, 44100);
}

TEST(DecodeAudio, StereoAacInMp4WithDelayedSoundGivesTheSamplesAndTheOffset) {
  TempDir dir;
  const auto clip = dir.path() / "clip.mp4";
  Ffmpeg({"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:d=1.2", "-itsoffset", "0.3", "-f",
          "lavfi", "-i", kStereo, "-c:v", "libx264", "-c:a", "aac", "-shortest", clip.string()});
  ExpectSameAsTheProgram(clip, 44100);
  const AudioTrack track = *DecodeAudio(clip);
  EXPECT_NEAR(track.start_s, ProbedStart(clip, "a:0") - ProbedStart(clip, "v:0"), 1e-6);
  EXPECT_GT(track.start_s, 0.25);
}

TEST(DecodeAudio, MonoWavAtSixteenKilohertz) {
  TempDir dir;
  const auto wav = dir.path() / "speech.wav";
  Ffmpeg({"-f", "lavfi", "-i", "sine=f=300:r=16000:d=1", "-c:a", "pcm_s16le", wav.string()});
  ExpectSameAsTheProgram(wav, 16000);
  EXPECT_EQ(DecodeAudio(wav)->start_s, 0.0);  // no video: the sound's own clock
}

TEST(DecodeAudio, AFileWithoutSoundHasNone) {
  TempDir dir;
  const auto clip = dir.path() / "silent.mp4";
  Ffmpeg(
      {"-f", "lavfi", "-i", "testsrc=size=64x48:rate=25:d=0.4", "-c:v", "libx264", clip.string()});
  EXPECT_FALSE(DecodeAudio(clip).has_value());
}

TEST(DecodeAudio, BadFilesAreOneLineErrorsNamingThem) {
  TempDir dir;
  const auto missing = dir.path() / "missing.wav";
  EXPECT_EQ(avp::testing::ErrorOf([&] { DecodeAudio(missing); }),
            missing.string() + ": no such file");
  const auto text = dir.path() / "notes.wav";
  std::ofstream(text) << "not a sound\n";
  const std::string error = avp::testing::ErrorOf([&] { DecodeAudio(text); });
  EXPECT_EQ(error.rfind(text.string() + ": ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

}  // namespace
}  // namespace avp::video
