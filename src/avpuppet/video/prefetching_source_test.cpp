#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "avpuppet/video/test_support.h"
#include "avpuppet/video/video_source.h"

namespace avp::video {
namespace {

using test_support::FakeSource;

TEST(PrefetchingSourceTest, DeliversAllFramesInOrder) {
  for (const int queue_size : {1, 2, 8, 100}) {
    PrefetchingSource source(std::make_unique<FakeSource>(FakeSource::Uniform(50, 25), 25),
                             queue_size);
    EXPECT_EQ(source.Info().description, "fake");
    Frame frame;
    int n = 0;
    while (source.Read(&frame)) {
      EXPECT_EQ(frame.index, n);
      EXPECT_EQ(frame.image.width(), n + 1);
      EXPECT_DOUBLE_EQ(frame.timestamp_s, n / 25.0);
      ++n;
    }
    EXPECT_EQ(n, 50) << "queue_size " << queue_size;
    EXPECT_FALSE(source.Read(&frame));  // stays at the end
  }
}

TEST(PrefetchingSourceTest, QueueIsBounded) {
  auto fake = std::make_unique<FakeSource>(std::vector<double>{}, 25);
  fake->set_endless(true);
  std::atomic<int>* reads = fake->reads();
  PrefetchingSource source(std::move(fake), 4);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // queue_size frames queued plus at most one being decoded.
  EXPECT_LE(reads->load(), 5);
  Frame frame;
  ASSERT_TRUE(source.Read(&frame));
  EXPECT_EQ(frame.index, 0);
}

TEST(PrefetchingSourceTest, EarlyDestructionDoesNotHang) {
  auto fake = std::make_unique<FakeSource>(std::vector<double>{}, 25);
  fake->set_endless(true);
  const auto start = std::chrono::steady_clock::now();
  {
    PrefetchingSource source(std::move(fake), 8);
    Frame frame;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(source.Read(&frame));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(PrefetchingSourceTest, DestructionWithoutReading) {
  PrefetchingSource source(std::make_unique<FakeSource>(FakeSource::Uniform(3, 25), 25));
}

TEST(PrefetchingSourceTest, DecodeErrorIsRethrownAfterEarlierFrames) {
  auto fake = std::make_unique<FakeSource>(FakeSource::Uniform(10, 25), 25);
  fake->set_fail_after(4);
  PrefetchingSource source(std::move(fake), 2);
  Frame frame;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(source.Read(&frame)) << i;
  try {
    source.Read(&frame);
    FAIL() << "expected the decode thread's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "fake decode failure");
  }
  EXPECT_FALSE(source.Read(&frame));
}

TEST(PrefetchingSourceTest, NullSourceIsRejected) {
  EXPECT_THROW(PrefetchingSource(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace avp::video
