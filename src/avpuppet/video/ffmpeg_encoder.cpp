#include "avpuppet/video/ffmpeg_encoder.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/child_process.h"

namespace avp::video {
namespace fs = std::filesystem;

struct FfmpegEncoder::Impl {
  fs::path path, partial;
  EncoderOptions options;
  std::unique_ptr<ChildProcess> ffmpeg;  // stdin: the frames; stderr: its messages
  bool running = false;
  bool committed = false;
  std::string stderr_text;
  std::thread reader;  // drains stderr so ffmpeg never blocks on it

  std::string LastError() const { return LastLine(stderr_text); }

  // Closes ffmpeg's input and waits for it.
  int Wait() {
    ffmpeg->in().Reset();
    if (reader.joinable()) reader.join();
    running = false;
    return ffmpeg->Wait();
  }

  void Abandon() {
    ffmpeg->Kill();
    if (reader.joinable()) reader.join();
    running = false;
    DiscardPartial(partial);
  }
};

std::optional<std::string> ContainerFor(const fs::path& output) {
  std::string extension = output.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".mp4" || extension == ".m4v") return "mp4";
  if (extension == ".mov") return "mov";
  if (extension == ".mkv") return "matroska";
  return std::nullopt;
}

std::string CheckVideoOutputName(const fs::path& output) {
  if (ContainerFor(output)) return "";
  return output.string() +
         ": avpuppet writes H.264 video with AAC sound, in MP4, MOV or Matroska: name the file "
         ".mp4, .mov or .mkv";
}

FfmpegEncoder::FfmpegEncoder(fs::path path, const EncoderOptions& o) : impl_(new Impl) {
  if (o.width <= 0 || o.height <= 0 || o.width % 2 || o.height % 2 || !(o.fps > 0))
    throw std::invalid_argument("encoder: bad frame size or rate");
  const std::optional<std::string> container = ContainerFor(path);
  if (!container) throw std::invalid_argument(CheckVideoOutputName(path));
  impl_->path = std::move(path);
  impl_->partial = PartialPath(impl_->path);
  impl_->options = o;
  // Fail early, with our own message, when the folder cannot take the file. The temporary file
  // then exists from the start (ffmpeg overwrites it), as the only file beside the output.
  { AtomicFileWriter probe(impl_->path); }
  std::ofstream{impl_->partial, std::ios::binary};

  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", o.width, o.height);
  std::snprintf(rate, sizeof rate, "%.6f", o.fps);
  std::vector<std::string> args = {"ffmpeg", "-nostdin", "-v",       "error", "-y",
                                   "-f",     "rawvideo", "-pix_fmt", "bgr24", "-s",
                                   size,     "-r",       rate,       "-i",    "pipe:0"};
  if (!o.audio.empty()) {
    if (o.audio_start_s > 0) args.insert(args.end(), {"-ss", std::to_string(o.audio_start_s)});
    args.insert(args.end(), {"-i", o.audio.string(), "-map", "0:v:0", "-map", "1:a:0"});
    std::string filters;
    if (o.audio_delay_s > 0) {
      char delay[64];
      std::snprintf(delay, sizeof delay, "adelay=%.3f:all=1", 1000.0 * o.audio_delay_s);
      filters = delay;
    }
    if (o.pad_audio) filters += std::string(filters.empty() ? "" : ",") + "apad";
    if (!filters.empty())
      args.insert(args.end(), {"-af", filters, "-c:a", "aac", "-b:a", "160k"});
    else if (o.audio_codec == "aac")
      args.insert(args.end(), {"-c:a", "copy"});
    else
      args.insert(args.end(), {"-c:a", "aac", "-b:a", "160k"});
    // The video's end ends the file (apad's silence would go on for ever).
    args.push_back("-shortest");
  }
  args.insert(args.end(), {"-c:v", "libx264", "-preset", o.preset, "-crf", std::to_string(o.crf),
                           "-pix_fmt", "yuv420p"});
  // The index first, so that a player (and the experiment page) can start before the end.
  if (*container != "matroska") args.insert(args.end(), {"-movflags", "+faststart"});
  args.insert(args.end(), {"-f", *container, impl_->partial.string()});

  try {
    impl_->ffmpeg = std::make_unique<ChildProcess>(
        args, ChildStreams{.in = ChildStream::kPipe,
                           .out = ChildStream::kInherit,
                           .err = ChildStream::kPipe,
                           .own_process_group = o.own_process_group});
  } catch (...) {
    DiscardPartial(impl_->partial);
    throw;
  }
  impl_->running = true;
  impl_->reader = std::thread([impl = impl_.get()] {
    char buf[1024];
    ssize_t n;
    while ((n = read(impl->ffmpeg->err().get(), buf, sizeof buf)) > 0)
      impl->stderr_text.append(buf, static_cast<std::size_t>(n));
  });
}

FfmpegEncoder::~FfmpegEncoder() {
  if (impl_->running) impl_->Abandon();
  if (impl_->reader.joinable()) impl_->reader.join();
  if (!impl_->committed) DiscardPartial(impl_->partial);
}

void FfmpegEncoder::Write(const Image& image) {
  const EncoderOptions& o = impl_->options;
  if (image.width() != o.width || image.height() != o.height || image.channels() != 3)
    throw std::invalid_argument("encoder: frame of the wrong size");
  // A write to a pipe whose reader died is an error here, not a SIGPIPE death.
  if (!impl_->ffmpeg->WriteInput(image.data(),
                                 image.stride() * static_cast<std::size_t>(image.height()))) {
    // The temporary file goes with the encoder (the destructor removes it without a commit).
    const int status = impl_->Wait();
    std::string why = impl_->LastError();
    // ffmpeg ends quietly (status 0) where the sound ends the stream (-shortest).
    if (why.empty() && status == 0 && !o.audio.empty() && !o.pad_audio)
      why = "the audio ended before the video (pad_audio pads it)";
    throw std::runtime_error(impl_->path.string() + ": ffmpeg stopped (status " +
                             std::to_string(status) + ")" + (why.empty() ? "" : ": " + why));
  }
}

void FfmpegEncoder::Commit() {
  const int status = impl_->Wait();
  if (status != 0) {
    DiscardPartial(impl_->partial);
    throw std::runtime_error(impl_->path.string() + ": ffmpeg failed (status " +
                             std::to_string(status) + "): " + impl_->LastError());
  }
  CommitPartial(impl_->partial, impl_->path);
  impl_->committed = true;
}

}  // namespace avp::video
