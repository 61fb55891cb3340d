// A camera as live wants it: a thread of its own reads every frame the camera delivers, and
// Read() hands over the newest one not handed over yet (waiting for it if need be), so a reader
// slower than the camera gets the present, never a backlog of old frames; those it skipped are
// counted as dropped. A frame's capture time is when the camera's read returned it.
#pragma once

#include <array>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "avpuppet/live/realtime_source.h"

namespace avp::live {

class LatestFrameSource : public LiveSource {
 public:
  explicit LatestFrameSource(std::unique_ptr<video::VideoSource> source);
  // Stops the reading thread (after the read it is in, at most a frame period for a camera).
  ~LatestFrameSource() override;
  LatestFrameSource(const LatestFrameSource&) = delete;
  LatestFrameSource& operator=(const LatestFrameSource&) = delete;

  const video::StreamInfo& Info() const override { return source_->Info(); }
  // The newest frame not handed over yet; false once the source has ended and every frame was
  // handed over or skipped. Rethrows what the source's Read threw.
  bool Read(Frame* frame) override;
  Clock::time_point CaptureTime(const Frame& frame) const override;
  long long dropped() const override;

 private:
  void ReadAll();

  std::unique_ptr<video::VideoSource> source_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<Frame> newest_;  // read, not handed over
  bool ended_ = false, stop_ = false;
  std::exception_ptr error_;
  long long handed_ = 0, read_ = 0;
  // The capture times of the latest frames read, by index modulo the size.
  std::array<std::pair<int, Clock::time_point>, 16> captured_{};
  std::thread thread_;
};

}  // namespace avp::live
