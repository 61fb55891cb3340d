// Internal to the video stage: frame-rate resampling by dropping and repeating whole frames.
//
// Output frame k has timestamp k / output_fps and shows the latest source frame whose
// timestamp is <= k / output_fps + half a source period. The half period makes the choice
// robust to timestamp jitter and rounding (a source frame 0.1 ms late still counts as "on
// time"). The stream ends after the last output time that lies before the end of the last
// source frame (its timestamp plus one source period), so 75 frames at 25 fps become 90 at
// 30 fps and 216 frames at 30 fps become 180 at 25 fps.
#pragma once

#include <memory>

#include "avpuppet/video/video_source.h"

namespace avp::video {

class ResampleRule {
 public:
  // source_fps <= 0 (unknown) uses output_fps for the tolerance and the last frame's length.
  ResampleRule(double source_fps, double output_fps);

  double OutputTime(int k) const { return k / output_fps_; }
  // True when a source frame at `source_ts` may be shown by output frame k (or later).
  bool Due(double source_ts, int k) const;
  // True when output frame k still lies within a stream whose last frame is at `last_ts`.
  bool WithinStream(double last_ts, int k) const;

 private:
  double output_fps_;
  double source_period_;
};

// Wraps `source`, resampling it to `output_fps` (> 0). Frames that are shown once are moved
// through without copying; only repeated frames are copied. Info().output_fps is output_fps.
std::unique_ptr<VideoSource> MakeResamplingSource(std::unique_ptr<VideoSource> source,
                                                  double output_fps);

}  // namespace avp::video
