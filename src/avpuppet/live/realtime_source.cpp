#include "avpuppet/live/realtime_source.h"

#include <thread>
#include <utility>

namespace avp::live {

RealtimeSource::RealtimeSource(std::unique_ptr<video::VideoSource> source,
                               std::function<Clock::time_point()> now,
                               std::function<void(Clock::time_point)> sleep_until)
    : source_(std::move(source)), now_(std::move(now)), sleep_until_(std::move(sleep_until)) {
  if (!sleep_until_) sleep_until_ = [](Clock::time_point t) { std::this_thread::sleep_until(t); };
}

RealtimeSource::Clock::time_point RealtimeSource::DueTime(const Frame& frame) const {
  return start_ + std::chrono::round<Clock::duration>(
                      std::chrono::duration<double>(frame.timestamp_s - first_timestamp_s_));
}

bool RealtimeSource::Read(Frame* frame) {
  if (!source_->Read(frame)) return false;
  if (!started_) {
    started_ = true;
    start_ = now_();
    first_timestamp_s_ = frame->timestamp_s;
    return true;
  }
  // Late by a period or more: the next frame is due too, so this one would only add lag.
  const double fps = Info().output_fps > 0 ? Info().output_fps : 25.0;
  const auto period = std::chrono::round<Clock::duration>(std::chrono::duration<double>(1.0 / fps));
  Frame next;
  while (now_() >= DueTime(*frame) + period) {
    if (!source_->Read(&next)) return true;  // the last frame, late: still worth showing
    *frame = std::move(next);
    ++dropped_;
  }
  const Clock::time_point due = DueTime(*frame);
  if (now_() < due) sleep_until_(due);
  return true;
}

}  // namespace avp::live
