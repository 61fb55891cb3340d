#include "avpuppet/video/resample.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "avpuppet/video/test_support.h"

namespace avp::video {
namespace {

using test_support::FakeSource;

struct Output {
  std::vector<int> source;  // source frame shown by each output frame
  std::vector<double> timestamps;
  std::vector<int> indices;
};

Output Resample(std::vector<double> timestamps, double source_fps, double output_fps) {
  auto resampled = MakeResamplingSource(
      std::make_unique<FakeSource>(std::move(timestamps), source_fps), output_fps);
  EXPECT_DOUBLE_EQ(resampled->Info().output_fps, output_fps);
  EXPECT_DOUBLE_EQ(resampled->Info().native_fps, source_fps);
  Output out;
  Frame frame;
  while (resampled->Read(&frame)) {
    out.source.push_back(frame.image.width() - 1);
    out.timestamps.push_back(frame.timestamp_s);
    out.indices.push_back(frame.index);
  }
  return out;
}

void ExpectRegularTimestamps(const Output& out, double fps) {
  for (std::size_t k = 0; k < out.timestamps.size(); ++k) {
    EXPECT_EQ(out.indices[k], static_cast<int>(k));
    EXPECT_NEAR(out.timestamps[k], static_cast<double>(k) / fps, 1e-12) << "k=" << k;
  }
}

TEST(ResampleTest, SameRateIsIdentity) {
  const Output out = Resample(FakeSource::Uniform(75, 25), 25, 25);
  ASSERT_EQ(out.source.size(), 75u);
  for (int k = 0; k < 75; ++k) EXPECT_EQ(out.source[static_cast<std::size_t>(k)], k);
  ExpectRegularTimestamps(out, 25);
}

TEST(ResampleTest, ThirtyToTwentyFiveDropsOneInSix) {
  const Output out = Resample(FakeSource::Uniform(216, 30), 30, 25);
  ASSERT_EQ(out.source.size(), 180u);  // 7.2 s at 25 fps
  ExpectRegularTimestamps(out, 25);
  // Each group of 6 source frames yields 5 outputs: source 0,1,2,4,5 then 6,7,8,10,11, ...
  const std::vector<int> first = {0, 1, 2, 4, 5, 6, 7, 8, 10, 11};
  EXPECT_EQ(std::vector<int>(out.source.begin(), out.source.begin() + 10), first);
  for (std::size_t k = 1; k < out.source.size(); ++k) {
    const int step = out.source[k] - out.source[k - 1];
    EXPECT_TRUE(step == 1 || step == 2) << "k=" << k;
  }
  // No repeats, and exactly 36 drops (216 - 180).
  std::vector<int> unique(out.source);
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  EXPECT_EQ(unique.size(), out.source.size());
}

TEST(ResampleTest, TwentyFiveToThirtyRepeatsOneInFive) {
  const Output out = Resample(FakeSource::Uniform(75, 25), 25, 30);
  ASSERT_EQ(out.source.size(), 90u);  // 3.0 s at 30 fps
  ExpectRegularTimestamps(out, 30);
  const std::vector<int> first = {0, 1, 2, 3, 3, 4, 5, 6, 7, 8, 8, 9};
  EXPECT_EQ(std::vector<int>(out.source.begin(), out.source.begin() + 12), first);
  int repeats = 0;
  for (std::size_t k = 1; k < out.source.size(); ++k) {
    const int step = out.source[k] - out.source[k - 1];
    EXPECT_TRUE(step == 0 || step == 1) << "k=" << k;
    repeats += step == 0;
  }
  EXPECT_EQ(repeats, 15);
  EXPECT_EQ(out.source.back(), 74);  // every source frame is shown
}

TEST(ResampleTest, JitterDoesNotChangeTheChoice) {
  // POS_MSEC-style timestamps with +-2 ms of noise pick the same frames as exact ones.
  std::vector<double> jittered = FakeSource::Uniform(216, 30);
  for (std::size_t j = 0; j < jittered.size(); ++j) jittered[j] += (j % 3 == 0 ? 0.002 : -0.002);
  jittered[0] = 0;
  EXPECT_EQ(Resample(jittered, 30, 25).source,
            Resample(FakeSource::Uniform(216, 30), 30, 25).source);
}

TEST(ResampleTest, GapsAreFilledWithTheLatestFrame) {
  // Frames 0.00, 0.04, then a 0.12 s gap (two dropped frames), then regular again.
  const Output out = Resample({0.0, 0.04, 0.16, 0.20}, 25, 25);
  EXPECT_EQ(out.source, (std::vector<int>{0, 1, 1, 1, 2, 3}));
  ExpectRegularTimestamps(out, 25);
}

TEST(ResampleTest, LateStartRepeatsTheFirstFrame) {
  const Output out = Resample({0.08, 0.12}, 25, 25);
  EXPECT_EQ(out.source, (std::vector<int>{0, 0, 0, 1}));
}

TEST(ResampleTest, EmptyAndSingleFrameStreams) {
  EXPECT_TRUE(Resample({}, 25, 25).source.empty());
  EXPECT_EQ(Resample({0.0}, 25, 25).source, std::vector<int>{0});
  EXPECT_EQ(Resample({0.0}, 25, 50).source, (std::vector<int>{0, 0}));
}

TEST(ResampleTest, RuleTolerance) {
  const ResampleRule rule(30, 25);
  EXPECT_TRUE(rule.Due(0.0, 0));
  EXPECT_TRUE(rule.Due(1.0 / 60, 0));  // exactly half a source period late: still due
  EXPECT_FALSE(rule.Due(1.0 / 60 + 1e-4, 0));
  EXPECT_TRUE(rule.WithinStream(7.0 + 5.0 / 30, 179));
  EXPECT_FALSE(rule.WithinStream(7.0 + 5.0 / 30, 180));
  EXPECT_THROW(ResampleRule(25, 0), std::invalid_argument);
}

}  // namespace
}  // namespace avp::video
