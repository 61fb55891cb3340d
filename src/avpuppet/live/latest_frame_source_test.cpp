#include "avpuppet/live/latest_frame_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

namespace avp::live {
namespace {

// A camera: `count` frames, one every `period`, then the end (or a failure).
class FakeCamera : public video::VideoSource {
 public:
  FakeCamera(int count, std::chrono::milliseconds period, bool fail_at_end = false)
      : count_(count), period_(period), fail_at_end_(fail_at_end) {
    info_.output_fps = info_.native_fps = 1000.0 / static_cast<double>(period.count());
  }
  const video::StreamInfo& Info() const override { return info_; }
  bool Read(Frame* frame) override {
    std::this_thread::sleep_for(period_);
    if (next_ == count_) {
      if (fail_at_end_) throw std::runtime_error("camera 0: unplugged");
      return false;
    }
    frame->index = next_;
    frame->timestamp_s = next_ * period_.count() / 1000.0;
    ++next_;
    return true;
  }

 private:
  video::StreamInfo info_;
  int count_, next_ = 0;
  std::chrono::milliseconds period_;
  bool fail_at_end_;
};

TEST(LatestFrameSourceTest, AReaderAsFastAsTheCameraGetsEveryFrame) {
  LatestFrameSource source(std::make_unique<FakeCamera>(10, std::chrono::milliseconds(5)));
  Frame frame;
  int expected = 0;
  while (source.Read(&frame)) EXPECT_EQ(frame.index, expected++);
  EXPECT_EQ(expected, 10);
  EXPECT_EQ(source.dropped(), 0);
}

TEST(LatestFrameSourceTest, ASlowReaderGetsTheNewestFrameAndTheRestAreDropped) {
  LatestFrameSource source(std::make_unique<FakeCamera>(40, std::chrono::milliseconds(5)));
  Frame frame;
  int previous = -1, got = 0;
  while (source.Read(&frame)) {
    EXPECT_GT(frame.index, previous);
    const auto captured = source.CaptureTime(frame);
    // Handed over within a camera period or so of its capture, never from a backlog.
    const std::chrono::duration<double, std::milli> age = LiveSource::Clock::now() - captured;
    EXPECT_LT(age.count(), 40.0);
    previous = frame.index;
    ++got;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // 4 camera periods
  }
  EXPECT_LT(got, 20);
  EXPECT_EQ(got + source.dropped(), 40);
}

TEST(LatestFrameSourceTest, ACameraThatFailsIsAnErrorOnceItsFramesAreRead) {
  LatestFrameSource source(std::make_unique<FakeCamera>(2, std::chrono::milliseconds(2), true));
  Frame frame;
  int got = 0;
  try {
    while (source.Read(&frame)) ++got;
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "camera 0: unplugged");
  }
  EXPECT_LE(got, 2);
}

}  // namespace
}  // namespace avp::live
