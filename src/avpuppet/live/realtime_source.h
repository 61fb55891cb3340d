// A video file played at its own frame rate, as a camera would deliver it: Read() hands over a
// frame no earlier than its time since the first frame, and a reader that falls behind gets the
// latest frame that is due, the ones before it dropped, never a backlog.
//
// Not thread-safe (one reader, as any VideoSource).
#pragma once

#include <chrono>
#include <functional>
#include <memory>

#include "avpuppet/video/video_source.h"

namespace avp::live {

// A source of live frames: each has a capture time, and frames the reader was too slow for
// are dropped (counted), never queued.
class LiveSource : public video::VideoSource {
 public:
  using Clock = std::chrono::steady_clock;
  // When `frame` (one this source handed over, among the latest few) was captured.
  virtual Clock::time_point CaptureTime(const Frame& frame) const = 0;
  virtual long long dropped() const = 0;
};

class RealtimeSource : public LiveSource {
 public:
  // `now` and `sleep_until` are the clock's, replaceable for tests.
  explicit RealtimeSource(std::unique_ptr<video::VideoSource> source,
                          std::function<Clock::time_point()> now = Clock::now,
                          std::function<void(Clock::time_point)> sleep_until = nullptr);

  const video::StreamInfo& Info() const override { return source_->Info(); }
  // The next frame whose time has come: waits for it when early; when late by a frame period
  // or more, reads on to the latest frame that is due, counting the others as dropped.
  bool Read(Frame* frame) override;

  long long dropped() const override { return dropped_; }
  // When the first frame was handed over (its capture time, as a camera's).
  Clock::time_point start() const { return start_; }
  // When `frame` was due: start() + its time after the first frame's.
  Clock::time_point DueTime(const Frame& frame) const;
  Clock::time_point CaptureTime(const Frame& frame) const override { return DueTime(frame); }

 private:
  std::unique_ptr<video::VideoSource> source_;
  std::function<Clock::time_point()> now_;
  std::function<void(Clock::time_point)> sleep_until_;
  bool started_ = false;
  Clock::time_point start_;
  double first_timestamp_s_ = 0.0;
  long long dropped_ = 0;
};

}  // namespace avp::live
