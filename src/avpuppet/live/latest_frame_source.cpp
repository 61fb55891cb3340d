#include "avpuppet/live/latest_frame_source.h"

namespace avp::live {

LatestFrameSource::LatestFrameSource(std::unique_ptr<video::VideoSource> source)
    : source_(std::move(source)) {
  for (auto& c : captured_) c.first = -1;
  thread_ = std::thread([this] { ReadAll(); });
}

LatestFrameSource::~LatestFrameSource() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  thread_.join();
}

void LatestFrameSource::ReadAll() {
  try {
    for (;;) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) break;
      }
      Frame frame;
      if (!source_->Read(&frame)) break;
      const Clock::time_point now = Clock::now();
      const std::lock_guard<std::mutex> lock(mutex_);
      captured_[static_cast<std::size_t>(frame.index) % captured_.size()] = {frame.index, now};
      newest_ = std::move(frame);
      ++read_;
      ready_.notify_one();
    }
  } catch (...) {
    const std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  ended_ = true;
  ready_.notify_one();
}

bool LatestFrameSource::Read(Frame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [&] { return newest_.has_value() || ended_; });
  if (!newest_) {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    return false;
  }
  *frame = std::move(*newest_);
  newest_.reset();
  ++handed_;
  return true;
}

LiveSource::Clock::time_point LatestFrameSource::CaptureTime(const Frame& frame) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto& c = captured_[static_cast<std::size_t>(frame.index) % captured_.size()];
  return c.first == frame.index ? c.second : Clock::now();
}

long long LatestFrameSource::dropped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return read_ - handed_ - (newest_ ? 1 : 0);
}

}  // namespace avp::live
