// Video output for checking results by eye: H.264 MP4 through the ffmpeg program
// (ffmpeg_encoder.h).
#pragma once

#include <filesystem>
#include <memory>

#include "avpuppet/core/types.h"

namespace avp::video {

// Writes BGR frames of a fixed size to an MP4 (H.264). Frames go to a temporary file in the
// same folder; Commit() renames it to the final name. Destroyed without Commit(), the
// temporary file is removed. An odd width or height is encoded one pixel larger (the last
// column or row repeated): H.264 in 4:2:0 needs even sizes.
class VideoWriter {
 public:
  // Throws std::runtime_error if the folder cannot take the file or ffmpeg cannot start.
  VideoWriter(std::filesystem::path path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Requires image.width(), height() as given at construction and 3 channels.
  // Throws std::runtime_error if ffmpeg has stopped.
  void Write(const Image& image);
  // Throws std::runtime_error with ffmpeg's last message if the encode failed.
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
