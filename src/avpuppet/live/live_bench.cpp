#include "avpuppet/live/live_bench.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "avpuppet/core/statistics.h"
#include "avpuppet/live/live_job.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/opencv_interop.h"
#include "avpuppet/video/video_source.h"

namespace avp::live {
namespace {

// The clip's frames letterboxed into width x height, repeated for `seconds` at 25 fps.
long long WriteLoopedInput(const std::filesystem::path& clip, double seconds, int width, int height,
                           const std::filesystem::path& output) {
  video::SourceOptions source;
  source.path = clip;
  source.resample_fps = 25.0;
  std::vector<Image> frames;
  {
    std::unique_ptr<video::VideoSource> video = video::VideoSource::Open(source);
    Frame frame;
    while (video->Read(&frame)) {
      Image boxed(width, height, 3);
      cv::Mat canvas = video::AsMat(boxed);
      canvas.setTo(cv::Scalar(0, 0, 0));
      const double scale =
          std::min(double(width) / frame.image.width(), double(height) / frame.image.height());
      const int w = static_cast<int>(std::lround(frame.image.width() * scale));
      const int h = static_cast<int>(std::lround(frame.image.height() * scale));
      cv::resize(video::AsMat(frame.image),
                 canvas(cv::Rect((width - w) / 2, (height - h) / 2, w, h)), cv::Size(w, h), 0, 0,
                 cv::INTER_AREA);
      frames.push_back(std::move(boxed));
    }
  }
  if (frames.empty()) throw std::runtime_error(clip.string() + ": no frames");
  video::EncoderOptions e;
  e.width = width;
  e.height = height;
  e.fps = 25.0;
  e.crf = 18;
  video::FfmpegEncoder encoder(output, e);
  const long long total = std::llround(seconds * 25.0);
  for (long long i = 0; i < total; ++i)
    encoder.Write(frames[static_cast<std::size_t>(i) % frames.size()]);
  encoder.Commit();
  return total;
}

// A UDP port on localhost that a socket holds for the bench (what it is sent is left unread):
// the VMC bundles go to a port that exists, as to a receiver.
class UdpSink {
 public:
  UdpSink() : fd_(socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
        getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0)
      throw std::runtime_error("bench live: cannot open a UDP port on 127.0.0.1");
    port_ = ntohs(address.sin_port);
  }
  ~UdpSink() {
    if (fd_ >= 0) close(fd_);
  }
  UdpSink(const UdpSink&) = delete;
  UdpSink& operator=(const UdpSink&) = delete;
  int port() const { return port_; }

 private:
  int fd_;
  int port_ = 0;
};

}  // namespace

std::vector<LiveBenchRow> BenchLive(const LiveBenchOptions& options) {
  const auto set = [](const char* name) {
    const char* value = std::getenv(name);
    return value && *value;
  };
  if (!set("DISPLAY") && !set("WAYLAND_DISPLAY"))
    throw std::runtime_error(
        "bench live draws in a window: run it with a display (xvfb-run -a "
        "avpuppet bench live ... gives a virtual one)");
  std::filesystem::create_directories(options.scratch);
  const std::filesystem::path input = options.scratch / "live-input.mp4";
  struct Cleanup {
    std::filesystem::path path;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  } cleanup{input};
  const long long total =
      WriteLoopedInput(options.clip, options.seconds, options.width, options.height, input);

  // The speaker's model, calibrated on the clip itself, as `params --save-model` would.
  std::unique_ptr<tracking::FaceTracker> tracker = tracking::CreateFaceTracker(options.tracking);
  const articulatory::ArticulatoryModel model =
      pipeline::ParamsForInput(options.clip.string(), {}, tracker.get()).model;

  const UdpSink receiver;
  std::vector<LiveBenchRow> rows;
  for (const puppet::AvatarChoice& avatar : options.avatars) {
    LiveOptions live;
    live.input = input.string();
    live.realtime = true;
    live.model = &model;
    live.vmc = OscEndpoint{"127.0.0.1", receiver.port()};
    live.view.window = true;
    live.view.avatar = avatar;
    live.view.width = options.width;
    live.view.height = options.height;
    // A second of frames first, not timed: the renderer compiles its shaders, the caches fill.
    LiveOptions warm_up = live;
    warm_up.realtime = false;
    int seen = 0;
    warm_up.cancelled = [&seen] { return ++seen >= 25; };
    RunLive(warm_up, *tracker);
    const LiveResult r = RunLive(live, *tracker);
    if (!r.window_error.empty()) throw std::runtime_error(r.window_error);
    LiveBenchRow row;
    row.avatar = avatar.name;
    row.frames = total;
    row.processed = r.frames;
    row.dropped = r.dropped;
    row.drawn = static_cast<long long>(r.shown_ms.size());
    std::vector<double> state, sent;
    for (const FrameTimes& t : r.times) {
      state.push_back(t.face_state_ms);
      sent.push_back(t.sent_ms);
    }
    row.state_p50 = Percentile(state, 50);
    row.state_p95 = Percentile(state, 95);
    row.sent_p50 = Percentile(sent, 50);
    row.sent_p95 = Percentile(sent, 95);
    row.shown_p50 = Percentile(r.shown_ms, 50);
    row.shown_p95 = Percentile(r.shown_ms, 95);
    if (!r.rss_mb.empty()) {
      row.rss_start_mb = r.rss_mb.front();
      row.rss_end_mb = r.rss_mb.back();
    }
    row.backend = r.backend;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace avp::live
