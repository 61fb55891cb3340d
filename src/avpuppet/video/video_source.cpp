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

#include "avpuppet/video/image_io.h"
#include "avpuppet/video/libav_decoder.h"
#include "avpuppet/video/resample.h"

namespace avp::video {
namespace fs = std::filesystem;

namespace {

// Used for index-based timestamps when a container reports no usable frame rate.
constexpr double kFallbackFps = 25.0;

bool UsableFps(double fps) { return std::isfinite(fps) && fps > 0.0 && fps < 10000.0; }

std::string Describe(const std::string& what, int width, int height, double fps) {
  std::ostringstream out;
  out << what << ' ' << width << 'x' << height << ' ' << fps << " fps";
  return out.str();
}

// A video file or a camera through FFmpeg's libraries (libav_decoder.h).
class CaptureSource : public VideoSource {
 public:
  CaptureSource(std::unique_ptr<LibavDecoder> decoder, std::string name, bool live)
      : decoder_(std::move(decoder)), name_(std::move(name)), live_(live) {}

  // Decodes the first frame now, so that Open() fails for files that open but do not decode
  // and Info() reports the size actually delivered. Returns false if there is no frame.
  bool Prime(const std::string& what) {
    const DecoderProperties& properties = decoder_->Properties();
    const double reported_fps = properties.fps;
    info_.native_fps = UsableFps(reported_fps) ? reported_fps : 0.0;
    index_fps_ = UsableFps(reported_fps) ? reported_fps : kFallbackFps;
    info_.width = properties.width;
    info_.height = properties.height;
    if (!live_ && properties.frame_count > 0 &&
        properties.frame_count <= std::numeric_limits<int>::max()) {
      info_.frame_count = static_cast<int>(properties.frame_count);
    }
    pending_.emplace();
    if (!Decode(&*pending_)) {
      pending_.reset();
      return false;
    }
    info_.width = pending_->image.width();
    info_.height = pending_->image.height();
    info_.output_fps = info_.native_fps > 0 ? info_.native_fps : index_fps_;
    info_.description = Describe(what, info_.width, info_.height, info_.output_fps);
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
    Image image;
    std::optional<double> position_s;
    bool ok = false;
    try {
      ok = decoder_->Read(&image, &position_s);
    } catch (const std::exception& e) {
      // A broken stream ends the video (video_source.h); say why rather than stop silently.
      std::cerr << "warning: " << name_ << ": decode error, stream ends: " << e.what() << '\n';
      ok = false;
    }
    if (!ok || image.empty()) {
      ended_ = true;
      return false;
    }
    frame->index = next_index_;
    frame->timestamp_s = NextTimestamp(position_s.value_or(0.0));
    frame->image = std::move(image);
    ++next_index_;
    return true;
  }

  // The decoder's position when it is finite and increasing; otherwise the index at the
  // nominal rate (files) or the wall clock (cameras, whose position is often a driver clock or
  // 0). Kept strictly increasing so resampling and tracking can rely on order.
  double NextTimestamp(double pos_s) {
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

  std::unique_ptr<LibavDecoder> decoder_;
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
  LibavDecoder::OpenError error = LibavDecoder::OpenError::kNone;
  std::unique_ptr<LibavDecoder> decoder = LibavDecoder::Open(path.string(), nullptr, &error);
  if (error == LibavDecoder::OpenError::kNoVideoStream) {
    throw std::runtime_error(cannot + " (no video stream)");
  }
  if (error == LibavDecoder::OpenError::kNoDecoder) {
    throw std::runtime_error(cannot + " (no decoder for its video codec)");
  }
  if (!decoder) throw std::runtime_error(cannot);
  // FFmpeg's tty demuxer renders any .txt-like file as "ansi" video; that is never a clip.
  if (decoder->Properties().text) throw std::runtime_error(cannot + " (a text file)");
  const std::string codec = decoder->Properties().codec;
  auto source = std::make_unique<CaptureSource>(std::move(decoder), path.string(), false);
  if (!source->Prime(codec)) throw std::runtime_error(cannot + " (no frames)");
  return source;
}

// /dev/videoN through libavdevice's video4linux2 input.
std::unique_ptr<VideoSource> OpenCamera(int index) {
  const std::string name = "camera " + std::to_string(index);
  const std::string cannot = "cannot open " + name;
  const std::string device = "/dev/video" + std::to_string(index);
  std::error_code ec;
  if (!fs::exists(device, ec)) throw std::runtime_error(cannot + ": there is no " + device);
  if (!RegisterCameraDevices()) throw std::runtime_error(cannot + " (libavdevice is missing)");
  LibavDecoder::OpenError error = LibavDecoder::OpenError::kNone;
  std::unique_ptr<LibavDecoder> decoder = LibavDecoder::Open(device, "video4linux2", &error);
  if (!decoder)
    throw std::runtime_error(cannot + " (" + device +
                             "): it does not stream; is another program using it, or may this "
                             "user not open it (the video group)?");
  auto source = std::make_unique<CaptureSource>(std::move(decoder), name, true);
  if (!source->Prime(name)) throw std::runtime_error(cannot + " (" + device + "): no frames");
  return source;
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

int ExpectedFrames(const StreamInfo& info) {
  if (!info.frame_count || *info.frame_count <= 0) return -1;
  if (info.output_fps > 0 && info.native_fps > 0 && info.output_fps != info.native_fps)
    return int(std::lround(*info.frame_count * info.output_fps / info.native_fps));
  return *info.frame_count;
}

int ExpectedFrames(const SourceOptions& options) {
  try {
    return ExpectedFrames(VideoSource::Open(options)->Info());
  } catch (const std::exception&) {
    return -1;
  }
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
