#include "avpuppet/live/realtime_source.h"

#include <gtest/gtest.h>

#include <memory>

namespace avp::live {
namespace {

using Clock = RealtimeSource::Clock;
using std::chrono::milliseconds;

// `count` frames at 25 fps, starting at `first_s`.
class FakeSource : public video::VideoSource {
 public:
  FakeSource(int count, double first_s) : count_(count), first_s_(first_s) {
    info_.output_fps = info_.native_fps = 25.0;
  }
  const video::StreamInfo& Info() const override { return info_; }
  bool Read(Frame* frame) override {
    if (next_ == count_) return false;
    frame->index = next_;
    frame->timestamp_s = first_s_ + next_ / 25.0;
    ++next_;
    return true;
  }

 private:
  video::StreamInfo info_;
  int count_, next_ = 0;
  double first_s_;
};

// A clock that moves only when told to, or when the source sleeps.
struct FakeClock {
  Clock::time_point now{};
};

std::unique_ptr<RealtimeSource> Paced(FakeClock& clock, int frames) {
  return std::make_unique<RealtimeSource>(
      std::make_unique<FakeSource>(frames, 0.5), [&clock] { return clock.now; },
      [&clock](Clock::time_point t) { clock.now = t; });
}

TEST(RealtimeSource, AFastReaderGetsEveryFrameAtItsTime) {
  FakeClock clock;
  auto source = Paced(clock, 10);
  Frame frame;
  int read = 0;
  while (source->Read(&frame)) {
    EXPECT_EQ(frame.index, read);
    // Handed over at its time after the first, never before.
    EXPECT_EQ(clock.now - source->start(), milliseconds(40 * read));
    EXPECT_EQ(source->DueTime(frame), clock.now);
    clock.now += milliseconds(5);  // the work on it
    ++read;
  }
  EXPECT_EQ(read, 10);
  EXPECT_EQ(source->dropped(), 0);
}

TEST(RealtimeSource, ASlowReaderGetsTheLatestFrameNotABacklog) {
  FakeClock clock;
  auto source = Paced(clock, 50);
  Frame frame;
  int read = 0;
  while (source->Read(&frame)) {
    // Within a frame period of the input, however slow the reader (but the last frame, which
    // comes late rather than not at all).
    if (frame.index < 49) {
      EXPECT_LT(clock.now - source->DueTime(frame), milliseconds(40));
    }
    clock.now += milliseconds(100);  // 2.5 frame periods of work per frame
    ++read;
  }
  EXPECT_EQ(read + source->dropped(), 50);
  EXPECT_GT(source->dropped(), 25);
  EXPECT_EQ(frame.index, 49);  // the last frame is not dropped
}

}  // namespace
}  // namespace avp::live
