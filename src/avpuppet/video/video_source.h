// Video input: one interface for a video file, a webcam and a folder of images.
//
// A VideoSource delivers frames in order, each with its index and timestamp. With
// Options::resample_fps > 0 the source is resampled to that rate (the paper works at 25 Hz):
// output frame k has timestamp k / fps and shows the latest source frame whose timestamp is
// <= k / fps (plus half a source frame period of tolerance), so frames are dropped or repeated
// as needed and no pixel is interpolated.
//
// Thread safety: one thread at a time. Use PrefetchingSource to decode on a second thread.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::video {

struct SourceOptions {
  enum class Kind { kAuto, kFile, kCamera, kImageFolder };
  Kind kind = Kind::kAuto;     // kAuto: a folder is an image folder, anything else a video file
  std::filesystem::path path;  // file or folder (kFile, kImageFolder, kAuto)
  int camera_index = 0;        // /dev/videoN (kCamera)
  double resample_fps = 0.0;   // > 0: resample to this rate; 0: native frames
  double folder_fps = 25.0;    // frame rate assigned to an image folder (timestamps = i / fps)

  // Empty if valid, else a one-line reason.
  std::string Check() const;
};

struct StreamInfo {
  int width = 0;
  int height = 0;
  double native_fps = 0.0;         // as reported by the container/camera (folder: folder_fps)
  double output_fps = 0.0;         // native_fps, or resample_fps when resampling
  std::optional<int> frame_count;  // native frames, when the container says (files, folders);
                                   // for files it is the container's figure, possibly estimated
  std::string description;         // e.g. "mpeg1video 360x288 25 fps" for messages
};

// The frames a source will deliver: the container's count, at output_fps when resampling; -1
// when the container does not say (a camera, some streams). For progress lines: a file's figure
// may be an estimate.
int ExpectedFrames(const StreamInfo& info);

class VideoSource {
 public:
  virtual ~VideoSource() = default;

  // Opens a source. Throws std::runtime_error with a one-line message naming the input when it
  // is missing, unreadable, or not a video (or a folder without images).
  static std::unique_ptr<VideoSource> Open(const SourceOptions& options);

  virtual const StreamInfo& Info() const = 0;

  // The next frame, or false at the end of the stream. A frame that fails to decode in the
  // middle of a stream ends it (files) or is skipped (image folders, with a warning on stderr).
  // All images of a folder must have the size of the first one; sizes are only known once an
  // image is decoded, so a differing image makes Read() throw std::runtime_error naming it
  // when it is reached. Image folder files are taken in byte order of their names.
  virtual bool Read(Frame* frame) = 0;
};

// ExpectedFrames of the source `options` describe, opened only for its header; -1 also when it
// cannot be opened (the pass over it then says why).
int ExpectedFrames(const SourceOptions& options);

// Wraps a source and decodes up to `queue_size` frames ahead on a background thread, so decode
// overlaps with tracking on a second core. Read() blocks until the next frame is ready.
class PrefetchingSource : public VideoSource {
 public:
  PrefetchingSource(std::unique_ptr<VideoSource> source, int queue_size = 8);
  ~PrefetchingSource() override;
  const StreamInfo& Info() const override;
  bool Read(Frame* frame) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avp::video
