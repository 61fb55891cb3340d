#include "avpuppet/video/resample.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace avp::video {
namespace {

// Absorbs floating-point noise in timestamps (POS_MSEC / 1000, k / fps) so that exact ties,
// e.g. 25 -> 30 fps where a source frame lands exactly on the tolerance edge, always resolve
// the same way.
constexpr double kEpsilonS = 1e-6;

class ResamplingSource : public VideoSource {
 public:
  ResamplingSource(std::unique_ptr<VideoSource> source, double output_fps)
      : source_(std::move(source)), info_(source_->Info()), rule_(info_.native_fps, output_fps) {
    std::ostringstream description;
    description << info_.description << ", resampled to " << output_fps << " fps";
    info_.output_fps = output_fps;
    info_.description = description.str();
  }

  const StreamInfo& Info() const override { return info_; }

  bool Read(Frame* frame) override {
    if (!primed_) {
      primed_ = true;
      has_next_ = source_->Read(&next_);
    }
    // Advance to the latest source frame due by output frame k. The first source frame is
    // taken even if it starts late: there is nothing earlier to show.
    while (has_next_ && (!has_current_ || rule_.Due(next_.timestamp_s, k_))) {
      current_ = std::move(next_);
      has_current_ = true;
      has_next_ = source_->Read(&next_);
    }
    if (!has_current_) return false;
    if (!has_next_ && !rule_.WithinStream(current_.timestamp_s, k_)) return false;

    // Copy only when output frame k + 1 shows this same source frame again.
    const bool repeats = has_next_ ? !rule_.Due(next_.timestamp_s, k_ + 1)
                                   : rule_.WithinStream(current_.timestamp_s, k_ + 1);
    if (repeats) {
      frame->image = current_.image;
    } else {
      frame->image = std::move(current_.image);
    }
    frame->index = k_;
    frame->timestamp_s = rule_.OutputTime(k_);
    ++k_;
    return true;
  }

 private:
  std::unique_ptr<VideoSource> source_;
  StreamInfo info_;
  ResampleRule rule_;
  bool primed_ = false;
  bool has_current_ = false;
  bool has_next_ = false;
  Frame current_;  // the latest source frame due so far; its image is moved out when last shown
  Frame next_;     // one frame of lookahead: needed to know whether current_ repeats
  int k_ = 0;
};

}  // namespace

ResampleRule::ResampleRule(double source_fps, double output_fps) : output_fps_(output_fps) {
  if (!(output_fps > 0) || !std::isfinite(output_fps)) {
    throw std::invalid_argument("resample fps must be positive");
  }
  const double fps = source_fps > 0 && std::isfinite(source_fps) ? source_fps : output_fps;
  source_period_ = 1.0 / fps;
}

bool ResampleRule::Due(double source_ts, int k) const {
  return source_ts <= OutputTime(k) + 0.5 * source_period_ + kEpsilonS;
}

bool ResampleRule::WithinStream(double last_ts, int k) const {
  return OutputTime(k) < last_ts + source_period_ - kEpsilonS;
}

std::unique_ptr<VideoSource> MakeResamplingSource(std::unique_ptr<VideoSource> source,
                                                  double output_fps) {
  return std::make_unique<ResamplingSource>(std::move(source), output_fps);
}

}  // namespace avp::video
