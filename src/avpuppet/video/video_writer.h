// Video output for checking results by eye: H.264 MP4 through OpenCV's FFmpeg backend.
#pragma once

#include <filesystem>
#include <memory>

#include "avpuppet/core/types.h"

namespace avp::video {

// Writes BGR frames of a fixed size to an MP4 (H.264). Frames go to a temporary file in the
// same folder; Commit() renames it to the final name. Destroyed without Commit(), the
// temporary file is removed.
class VideoWriter {
 public:
  // Throws std::runtime_error if no H.264 (or, failing that, MPEG-4 part 2) encoder can open.
  VideoWriter(std::filesystem::path path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Requires image.width(), height() as given at construction and 3 channels.
  void Write(const Image& image);
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Draws a track record onto a copy of `image`: the 68 landmarks as dots joined by the 300-W
// contour lines (jaw, brows, nose, eyes, lips), the face box, and the frame number/confidence
// as text; a failed frame gets a "no face" label and no points.
Image DrawTrackOverlay(const Image& image, const TrackRecord& record);

}  // namespace avp::video
