#include "avpuppet/video/video_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"
#include "avpuppet/video/resample.h"

namespace avp::video {
namespace fs = std::filesystem;

namespace {

// Used for index-based timestamps when a container reports no usable frame rate.
constexpr double kFallbackFps = 25.0;

bool UsableFps(double fps) { return std::isfinite(fps) && fps > 0.0 && fps < 10000.0; }

std::string FourccText(int fourcc) {
  std::string text;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xff);
    if (c > ' ' && c < 127) text += c;
  }
  return text;
}

// OpenCV reports either the container's codec tag or the first four letters of FFmpeg's codec
// name; map the common ones back to the names ffprobe prints.
std::string CodecName(int fourcc) {
  const std::string text = FourccText(fourcc);
  if (text == "avc1" || text == "h264" || text == "H264") return "h264";
  if (text == "hev1" || text == "hvc1" || text == "hevc") return "hevc";
  if (text == "mp4v" || text == "FMP4" || text == "XVID" || text == "DIVX") return "mpeg4";
  if (text == "mpeg") return "mpeg1/2video";
  return text.empty() ? "unknown codec" : text;
}

std::string Describe(const std::string& what, int width, int height, double fps) {
  std::ostringstream out;
  out << what << ' ' << width << 'x' << height << ' ' << fps << " fps";
  return out.str();
}

// Frames must be BGR (types.h); decoders and cameras occasionally deliver grey or BGRA.
Image ToBgrImage(const cv::Mat& mat) {
  if (mat.depth() == CV_8U && mat.channels() == 3) return ToImage(mat);
  cv::Mat bgr;
  if (mat.channels() == 4) {
    cv::cvtColor(mat, bgr, cv::COLOR_BGRA2BGR);
  } else if (mat.channels() == 1) {
    cv::cvtColor(mat, bgr, cv::COLOR_GRAY2BGR);
  } else {
    throw std::runtime_error("unsupported decoded frame type " + std::to_string(mat.type()));
  }
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  return ToImage(bgr);
}

// A video file or a camera through cv::VideoCapture.
class CaptureSource : public VideoSource {
 public:
  CaptureSource(cv::VideoCapture capture, std::string name, bool live)
      : capture_(std::move(capture)), name_(std::move(name)), live_(live) {}

  // Decodes the first frame now, so that Open() fails for files that open but do not decode
  // and Info() reports the size actually delivered. Returns false if there is no frame.
  bool Prime(const std::string& codec) {
    const double reported_fps = capture_.get(cv::CAP_PROP_FPS);
    info_.native_fps = UsableFps(reported_fps) ? reported_fps : 0.0;
    index_fps_ = UsableFps(reported_fps) ? reported_fps : kFallbackFps;
    info_.width = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    info_.height = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (!live_) {
      const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
      if (std::isfinite(count) && count > 0) info_.frame_count = static_cast<int>(count);
    }
    pending_.emplace();
    if (!Decode(&*pending_)) {
      pending_.reset();
      return false;
    }
    info_.width = pending_->image.width();
    info_.height = pending_->image.height();
    info_.output_fps = info_.native_fps > 0 ? info_.native_fps : index_fps_;
    info_.description = Describe(codec, info_.width, info_.height, info_.output_fps);
    return true;
  }

  const StreamInfo& Info() const override { return info_; }

  bool Read(Frame* frame) override {
    if (pending_) {
      *frame = std::move(*pending_);
      pending_.reset();
      return true;
    }
    return Decode(frame);
  }

 private:
  bool Decode(Frame* frame) {
    if (ended_) return false;
    // Decoding straight into the Frame's own buffer: OpenCV copies its converted frame into
    // the Mat header without reallocating when size and type match, so the only copy is
    // OpenCV's own.
    Image image;
    if (info_.width > 0 && info_.height > 0) image = Image(info_.width, info_.height, 3);
    cv::Mat mat = image.empty() ? cv::Mat() : AsMat(image);
    bool ok = false;
    try {
      ok = capture_.read(mat);
    } catch (const cv::Exception& e) {
      // A broken stream ends the video (video_source.h); say why rather than stop silently.
      std::cerr << "warning: " << name_ << ": decode error, stream ends: " << e.what() << '\n';
      ok = false;
    }
    if (!ok || mat.empty()) {
      ended_ = true;
      return false;
    }
    if (image.empty() || mat.data != image.data()) image = ToBgrImage(mat);

    frame->index = next_index_;
    frame->timestamp_s = NextTimestamp();
    frame->image = std::move(image);
    ++next_index_;
    return true;
  }

  // POS_MSEC when it is finite and increasing; otherwise the index at the nominal rate
  // (files) or the wall clock (cameras, whose position is often a driver clock or 0). Kept
  // strictly increasing so resampling and tracking can rely on order.
  double NextTimestamp() {
    const double pos_s = capture_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    const bool first = next_index_ == 0;
    double ts = std::numeric_limits<double>::quiet_NaN();
    if (live_) {
      const auto now = std::chrono::steady_clock::now();
      if (first) {
        clock_start_ = now;
        pos_origin_s_ = pos_s;
      }
      const double rel = pos_s - pos_origin_s_;
      if (std::isfinite(rel) && pos_s > 0 && (first || rel > last_ts_)) {
        ts = rel;
      } else {
        ts = std::chrono::duration<double>(now - clock_start_).count();
      }
    } else if (std::isfinite(pos_s) && pos_s >= 0 && (first || pos_s > last_ts_)) {
      ts = pos_s;
    } else {
      ts = next_index_ / index_fps_;
    }
    if (!first && !(ts > last_ts_)) ts = last_ts_ + 1.0 / index_fps_;
    last_ts_ = ts;
    return ts;
  }

  cv::VideoCapture capture_;
  std::string name_;
  bool live_;
  StreamInfo info_;
  double index_fps_ = kFallbackFps;
  std::optional<Frame> pending_;
  int next_index_ = 0;
  double last_ts_ = 0.0;
  double pos_origin_s_ = 0.0;
  std::chrono::steady_clock::time_point clock_start_;
  bool ended_ = false;
};

// A folder of still images in file-name order, timestamps i / folder_fps by file position.
class FolderSource : public VideoSource {
 public:
  FolderSource(fs::path folder, std::vector<fs::path> files, double fps)
      : folder_(std::move(folder)), files_(std::move(files)), fps_(fps) {
    info_.native_fps = fps;
    info_.output_fps = fps;
    info_.frame_count = static_cast<int>(files_.size());
    pending_.emplace();
    if (!Load(&*pending_)) {
      throw std::runtime_error("cannot decode any image in folder: " + folder_.string());
    }
    std::ostringstream what;
    what << "image folder (" << files_.size() << " images)";
    info_.description = Describe(what.str(), info_.width, info_.height, fps);
  }

  const StreamInfo& Info() const override { return info_; }

  bool Read(Frame* frame) override {
    if (pending_) {
      *frame = std::move(*pending_);
      pending_.reset();
      return true;
    }
    return Load(frame);
  }

 private:
  bool Load(Frame* frame) {
    while (next_file_ < files_.size()) {
      const std::size_t position = next_file_++;
      const fs::path& file = files_[position];
      Image image;
      try {
        image = LoadImage(file);
      } catch (const std::runtime_error& e) {
        std::cerr << "warning: skipping image: " << e.what() << '\n';
        continue;
      }
      if (info_.width == 0) {
        info_.width = image.width();
        info_.height = image.height();
        first_file_ = file;
      } else if (image.width() != info_.width || image.height() != info_.height) {
        // Every later stage assumes one frame size per stream; resizing would silently change
        // landmark coordinates, so this is an error rather than a fix-up.
        std::ostringstream message;
        message << "image size differs in folder: " << file.string() << " is " << image.width()
                << 'x' << image.height() << ", expected " << info_.width << 'x' << info_.height
                << " (as " << first_file_.filename().string() << ")";
        throw std::runtime_error(message.str());
      }
      frame->index = next_index_++;
      frame->timestamp_s = static_cast<double>(position) / fps_;
      frame->image = std::move(image);
      return true;
    }
    return false;
  }

  fs::path folder_;
  std::vector<fs::path> files_;
  double fps_;
  StreamInfo info_;
  std::optional<Frame> pending_;
  std::size_t next_file_ = 0;
  int next_index_ = 0;
  fs::path first_file_;
};

std::unique_ptr<VideoSource> OpenFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("no such file: " + path.string());
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error("not a file: " + path.string());
  const std::string cannot = "cannot decode video: " + path.string();
  cv::VideoCapture capture;
  try {
    capture.open(path.string(), cv::CAP_FFMPEG);
  } catch (const cv::Exception&) {
    throw std::runtime_error(cannot);
  }
  if (!capture.isOpened()) throw std::runtime_error(cannot);
  const int fourcc = static_cast<int>(capture.get(cv::CAP_PROP_FOURCC));
  // FFmpeg's tty demuxer renders any .txt-like file as "ansi" video; that is never a clip.
  if (FourccText(fourcc) == "ansi") throw std::runtime_error(cannot + " (a text file)");
  auto source = std::make_unique<CaptureSource>(std::move(capture), path.string(), false);
  if (!source->Prime(CodecName(fourcc))) throw std::runtime_error(cannot + " (no frames)");
  return source;
}

// OpenCV logs a warning from every backend that fails to open a camera; our own one-line
// error says the same, so those are muted while probing (OpenCV's log level is process-wide).
class QuietOpenCvLog {
 public:
  QuietOpenCvLog()
      : previous_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR)) {}
  ~QuietOpenCvLog() { cv::utils::logging::setLogLevel(previous_); }
  QuietOpenCvLog(const QuietOpenCvLog&) = delete;
  QuietOpenCvLog& operator=(const QuietOpenCvLog&) = delete;

 private:
  cv::utils::logging::LogLevel previous_;
};

std::unique_ptr<VideoSource> OpenCamera(int index) {
  const std::string cannot = "cannot open camera " + std::to_string(index);
  const QuietOpenCvLog quiet;
  for (const int api : {static_cast<int>(cv::CAP_V4L2), static_cast<int>(cv::CAP_ANY)}) {
    cv::VideoCapture capture;
    try {
      capture.open(index, api);
    } catch (const cv::Exception&) {
      continue;
    }
    if (!capture.isOpened()) continue;
    auto source = std::make_unique<CaptureSource>(std::move(capture),
                                                  "camera " + std::to_string(index), true);
    if (source->Prime("camera " + std::to_string(index))) return source;
  }
  throw std::runtime_error(cannot);
}

std::unique_ptr<VideoSource> OpenFolder(const fs::path& folder, double fps) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw std::runtime_error("no such folder: " + folder.string());
  if (!fs::is_directory(folder, ec)) {
    throw std::runtime_error("not a folder: " + folder.string());
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec) && IsImageFile(entry.path())) files.push_back(entry.path());
  }
  if (ec) throw std::runtime_error("cannot list folder: " + folder.string() + ": " + ec.message());
  if (files.empty()) throw std::runtime_error("no images in folder: " + folder.string());
  // Byte order of the file names: predictable, and frame_0009 < frame_0010 for padded names.
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return std::make_unique<FolderSource>(folder, std::move(files), fps);
}

}  // namespace

std::string SourceOptions::Check() const {
  if (kind == Kind::kCamera) {
    if (camera_index < 0) return "camera index must be >= 0";
  } else if (path.empty()) {
    return "no input path given";
  }
  if (!std::isfinite(resample_fps) || resample_fps < 0) return "resample fps must be >= 0";
  if (!std::isfinite(folder_fps) || folder_fps <= 0) return "folder fps must be > 0";
  return "";
}

std::unique_ptr<VideoSource> VideoSource::Open(const SourceOptions& options) {
  QuietFfmpegLogs();
  if (const std::string reason = options.Check(); !reason.empty()) {
    throw std::runtime_error(reason);
  }
  std::unique_ptr<VideoSource> source;
  switch (options.kind) {
    case SourceOptions::Kind::kAuto: {
      std::error_code ec;
      if (fs::is_directory(options.path, ec)) {
        source = OpenFolder(options.path, options.folder_fps);
      } else {
        source = OpenFile(options.path);
      }
      break;
    }
    case SourceOptions::Kind::kFile:
      source = OpenFile(options.path);
      break;
    case SourceOptions::Kind::kCamera:
      source = OpenCamera(options.camera_index);
      break;
    case SourceOptions::Kind::kImageFolder:
      source = OpenFolder(options.path, options.folder_fps);
      break;
  }
  if (options.resample_fps > 0) {
    source = MakeResamplingSource(std::move(source), options.resample_fps);
  }
  return source;
}

// ---------------------------------------------------------------------------------------------
// PrefetchingSource

struct PrefetchingSource::Impl {
  std::unique_ptr<VideoSource> source;
  StreamInfo info;
  std::size_t capacity = 1;

  std::mutex mutex;
  std::condition_variable frame_ready;  // decode thread -> Read()
  std::condition_variable space_free;   // Read() / destructor -> decode thread
  std::deque<Frame> queue;
  bool finished = false;  // the decode thread has delivered its last frame
  bool stopping = false;  // the owner is being destroyed
  std::exception_ptr error;

  std::thread thread;

  void Run() {
    for (;;) {
      {
        std::unique_lock lock(mutex);
        space_free.wait(lock, [&] { return stopping || queue.size() < capacity; });
        if (stopping) break;
      }
      // Decode outside the lock so Read() can hand out queued frames meanwhile.
      Frame frame;
      bool ok = false;
      std::exception_ptr failure;
      try {
        ok = source->Read(&frame);
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard lock(mutex);
      if (failure || !ok) {
        error = failure;
        finished = true;
        frame_ready.notify_all();
        break;
      }
      queue.push_back(std::move(frame));
      frame_ready.notify_all();
    }
  }
};

PrefetchingSource::PrefetchingSource(std::unique_ptr<VideoSource> source, int queue_size)
    : impl_(std::make_unique<Impl>()) {
  if (!source) throw std::invalid_argument("PrefetchingSource: null source");
  impl_->info = source->Info();
  impl_->source = std::move(source);
  impl_->capacity = static_cast<std::size_t>(std::max(1, queue_size));
  impl_->thread = std::thread([impl = impl_.get()] { impl->Run(); });
}

PrefetchingSource::~PrefetchingSource() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->space_free.notify_all();
  // The thread finishes at most the one frame it is decoding, then exits.
  if (impl_->thread.joinable()) impl_->thread.join();
}

const StreamInfo& PrefetchingSource::Info() const { return impl_->info; }

bool PrefetchingSource::Read(Frame* frame) {
  std::unique_lock lock(impl_->mutex);
  impl_->frame_ready.wait(lock, [&] { return !impl_->queue.empty() || impl_->finished; });
  if (!impl_->queue.empty()) {
    *frame = std::move(impl_->queue.front());
    impl_->queue.pop_front();
    lock.unlock();
    impl_->space_free.notify_one();
    return true;
  }
  // Frames decoded before a failure are delivered first; the failure is raised once, after
  // which the stream simply ends.
  if (impl_->error) std::rethrow_exception(std::exchange(impl_->error, nullptr));
  return false;
}

}  // namespace avp::video
