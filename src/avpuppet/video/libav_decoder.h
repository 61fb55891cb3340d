// Decoding a video stream to BGR frames with FFmpeg's libraries (libavformat, libavcodec,
// libswscale), the way OpenCV 4.6's FFmpeg capture backend did before avpuppet dropped
// opencv_videoio: the same stream choice, frame rate, frame count, timestamps and colour
// conversion, so that frames are bit-identical to what cv::VideoCapture returned.
//
// Internal to the video stage (video_source.cpp, image_io.cpp): no FFmpeg type leaks out.
// Thread safety: one thread at a time per decoder; decoders are independent.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::video {

// Sets FFmpeg's process-wide log level to quiet (AV_LOG_QUIET) once, unless the user asked
// for its messages with AVP_FFMPEG_LOGLEVEL (a number, as av_log_set_level takes): avpuppet
// reports its own one-line errors instead of FFmpeg's diagnostics.
void QuietFfmpegLogs();

struct DecoderProperties {
  int width = 0;  // the stream's declared size (before any display rotation)
  int height = 0;
  double fps = 0;  // avg_frame_rate, else FFmpeg's guess, else 1 / time base (OpenCV's rule)
  long long frame_count = 0;  // nb_frames, else round(duration * fps) (OpenCV's rule); may be 0
  std::string codec;          // FFmpeg's codec name, e.g. "h264", "mpeg1video"
  bool text = false;          // the tty demuxer's "ansi" pseudo-video (any text file)
};

class LibavDecoder {
 public:
  // What went wrong when Open() returns null.
  enum class OpenError { kNone, kUnreadable, kNoVideoStream, kNoDecoder };

  // Opens `url` (a file path, or a device with `input_format`, e.g. "video4linux2") and the
  // decoder of its first video stream. Returns null and sets *error on failure; never throws
  // for bad input.
  static std::unique_ptr<LibavDecoder> Open(const std::string& url, const char* input_format,
                                            OpenError* error);
  ~LibavDecoder();
  LibavDecoder(const LibavDecoder&) = delete;
  LibavDecoder& operator=(const LibavDecoder&) = delete;

  const DecoderProperties& Properties() const { return properties_; }

  // Decodes the next frame as 8-bit BGR, rotated upright when the stream carries a display
  // rotation of a multiple of 90 degrees. *position_s is the frame's presentation time from the
  // stream's start (OpenCV's CAP_PROP_POS_MSEC / 1000), or nullopt when the frame has none.
  // Returns false at the end of the stream or when it stops decoding (a broken stream ends).
  bool Read(Image* image, std::optional<double>* position_s);

 private:
  struct Impl;
  explicit LibavDecoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  DecoderProperties properties_;
};

// Loads the V4L2 input device of libavdevice (opened with dlopen on first use, so programs that
// never open a camera do not pay for its ~80 extra shared libraries at start-up). Returns false
// if libavdevice is not installed.
bool RegisterCameraDevices();

}  // namespace avp::video
