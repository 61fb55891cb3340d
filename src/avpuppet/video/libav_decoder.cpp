#include "avpuppet/video/libav_decoder.h"

#include <dlfcn.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "avpuppet/video/libav_handles.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavdevice/version_major.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

namespace avp::video {

namespace {

using libav::CodecPtr;
using libav::FormatPtr;
using libav::FramePtr;
using libav::PacketPtr;
using libav::SwsPtr;

// OpenCV's thresholds (cap_ffmpeg_impl.hpp): a rate below eps_zero is "none"; a stream whose
// frames fail to decode this many times in a row has ended.
constexpr double kEpsZero = 0.000025;
constexpr int kMaxDecodeAttempts = 64;

double Seconds(AVRational r) { return r.num == 0 || r.den == 0 ? 0.0 : double(r.num) / r.den; }

// OpenCV's default decoder thread count: the usable CPUs, at most 16 (FFmpeg warns above).
int DecoderThreads() {
  int cpus = 0;
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) cpus = CPU_COUNT(&set);
  if (cpus <= 0) cpus = static_cast<int>(std::thread::hardware_concurrency());
  return std::clamp(cpus, 1, 16);
}

// The clockwise rotation (0, 90, 180, 270) that shows the frame upright, from the stream's
// display matrix: the direction the ffmpeg program (and later OpenCV versions) turn it. OpenCV 4.6
// turned the other way, which left portrait phone videos upside down. Other angles are
// ignored, as OpenCV does.
int RotationDegrees(const AVStream* stream) {
  const uint8_t* matrix = av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, nullptr);
  if (!matrix) return 0;
  const double angle = av_display_rotation_get(reinterpret_cast<const int32_t*>(matrix));
  if (!std::isfinite(angle)) return 0;
  int degrees = -static_cast<int>(std::lround(angle));
  if (degrees < 0) degrees += 360;
  return degrees == 90 || degrees == 180 || degrees == 270 ? degrees : 0;
}

Image Rotate(const Image& in, int degrees) {
  const int w = in.width(), h = in.height(), c = in.channels();
  Image out = degrees == 180 ? Image(w, h, c) : Image(h, w, c);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = in.row(y);
    for (int x = 0; x < w; ++x) {
      int ox = x, oy = y;
      if (degrees == 90) {  // clockwise
        ox = h - 1 - y;
        oy = x;
      } else if (degrees == 270) {
        ox = y;
        oy = w - 1 - x;
      } else {
        ox = w - 1 - x;
        oy = h - 1 - y;
      }
      std::memcpy(out.row(oy) + static_cast<std::size_t>(ox) * c,
                  src + static_cast<std::size_t>(x) * c, static_cast<std::size_t>(c));
    }
  }
  return out;
}

}  // namespace

void QuietFfmpegLogs() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* level = std::getenv("AVP_FFMPEG_LOGLEVEL");
    av_log_set_level(level && *level ? std::atoi(level) : AV_LOG_QUIET);
  });
}

bool RegisterCameraDevices() {
  static const bool registered = [] {
    const std::string name = "libavdevice.so." + std::to_string(LIBAVDEVICE_VERSION_MAJOR);
    // Never closed: the registered devices live inside it for the rest of the process.
    void* library = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) return false;
    using RegisterAll = void (*)();
    auto register_all = reinterpret_cast<RegisterAll>(dlsym(library, "avdevice_register_all"));
    if (!register_all) return false;
    register_all();
    return true;
  }();
  return registered;
}

struct LibavDecoder::Impl {
  FormatPtr format;
  CodecPtr codec;
  FramePtr frame = FramePtr(av_frame_alloc());
  FramePtr bgr = FramePtr(av_frame_alloc());
  PacketPtr packet = PacketPtr(av_packet_alloc());
  SwsPtr sws;
  AVPixelFormat sws_format = AV_PIX_FMT_NONE;
  AVStream* stream = nullptr;
  int stream_index = -1;
  int rotation = 0;
  bool ended = false;

  // OpenCV's grabFrame: frames left in the decoder first, then packets of the video stream;
  // at the end of the file the decoder is flushed. A packet the decoder refuses ends the
  // stream; frames that fail to decode are skipped, up to kMaxDecodeAttempts in a row.
  bool DecodeNext() {
    if (ended) return false;
    if (avcodec_receive_frame(codec.get(), frame.get()) >= 0) return true;
    int failures = 0;
    for (;;) {
      av_packet_unref(packet.get());
      const int read = av_read_frame(format.get(), packet.get());
      if (read == AVERROR(EAGAIN)) continue;
      // A read error other than the end of the file (a truncated or broken file) also ends the
      // input: the decoder gives what it holds, then the stream ends.
      const bool flush = read < 0;
      if (!flush && packet->stream_index != stream_index) continue;
      if (avcodec_send_packet(codec.get(), flush ? nullptr : packet.get()) < 0) break;
      const int received = avcodec_receive_frame(codec.get(), frame.get());
      if (received >= 0) return true;
      if (received == AVERROR(EAGAIN)) continue;
      if (received == AVERROR_EOF || ++failures > kMaxDecodeAttempts) break;
    }
    ended = true;
    return false;
  }

  // OpenCV 4.6's retrieveFrame: one bicubic swscale context over the coded size (which some
  // swscale paths need for alignment), into a 32-byte aligned BGR24 buffer; the stream's
  // declared size is kept. Like 4.6 (later OpenCV versions differ), swscale's default matrix
  // is used whatever colour space the stream declares: BT.601, the range from the pixel format.
  bool Convert(Image* image, const DecoderProperties& properties) {
    const int coded_width = codec->coded_width, coded_height = codec->coded_height;
    const auto source_format = static_cast<AVPixelFormat>(frame->format);
    // OpenCV makes the context once; a stream that changes its pixel format or coded size
    // midway gets a new one here rather than a conversion that reads past its planes.
    if (!sws || source_format != sws_format || bgr->width != coded_width ||
        bgr->height != coded_height) {
      sws_format = source_format;
      sws.reset(sws_getContext(coded_width, coded_height, source_format, coded_width, coded_height,
                               AV_PIX_FMT_BGR24, SWS_BICUBIC, nullptr, nullptr, nullptr));
      if (!sws) return false;
      av_frame_unref(bgr.get());
      bgr->format = AV_PIX_FMT_BGR24;
      bgr->width = coded_width;
      bgr->height = coded_height;
      if (av_frame_get_buffer(bgr.get(), 32) < 0) throw std::bad_alloc();
    }
    sws_scale(sws.get(), frame->data, frame->linesize, 0, frame->height, bgr->data, bgr->linesize);
    const int width = std::min(properties.width, coded_width);
    const int height = std::min(properties.height, coded_height);
    if (width <= 0 || height <= 0) return false;
    if (image->width() != width || image->height() != height || image->channels() != 3) {
      *image = Image(width, height, 3);
    }
    for (int y = 0; y < height; ++y) {
      std::memcpy(image->row(y), bgr->data[0] + static_cast<std::ptrdiff_t>(y) * bgr->linesize[0],
                  image->stride());
    }
    if (rotation != 0) *image = Rotate(*image, rotation);
    return true;
  }

  // OpenCV's picture_pts and dts_to_sec: the frame's pts unless it is missing or 0, else its
  // packet's dts; from the stream's start time.
  std::optional<double> Position() const {
    const int64_t pts =
        frame->pts != AV_NOPTS_VALUE && frame->pts != 0 ? frame->pts : frame->pkt_dts;
    if (pts == AV_NOPTS_VALUE) return std::nullopt;
    const int64_t start = stream->start_time == AV_NOPTS_VALUE ? 0 : stream->start_time;
    return static_cast<double>(pts - start) * Seconds(stream->time_base);
  }
};

LibavDecoder::LibavDecoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LibavDecoder::~LibavDecoder() = default;

std::unique_ptr<LibavDecoder> LibavDecoder::Open(const std::string& url, const char* input_format,
                                                 OpenError* error) {
  QuietFfmpegLogs();
  *error = OpenError::kUnreadable;
  auto impl = std::make_unique<Impl>();
  if (!impl->frame || !impl->bgr || !impl->packet) throw std::bad_alloc();

  const AVInputFormat* format = nullptr;
  if (input_format && !(format = av_find_input_format(input_format))) return nullptr;
  AVFormatContext* raw_format = nullptr;
  if (avformat_open_input(&raw_format, url.c_str(), format, nullptr) < 0) return nullptr;
  impl->format.reset(raw_format);
  if (avformat_find_stream_info(impl->format.get(), nullptr) < 0) return nullptr;

  // The first video stream, as OpenCV takes it (not av_find_best_stream's choice).
  for (unsigned i = 0; i < impl->format->nb_streams; ++i) {
    if (impl->format->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) {
      impl->stream_index = static_cast<int>(i);
      impl->stream = impl->format->streams[i];
      break;
    }
  }
  if (!impl->stream) {
    *error = OpenError::kNoVideoStream;
    return nullptr;
  }
  const AVCodecParameters* parameters = impl->stream->codecpar;
  const AVCodec* decoder = avcodec_find_decoder(parameters->codec_id);
  if (!decoder) {
    *error = OpenError::kNoDecoder;
    return nullptr;
  }
  impl->codec.reset(avcodec_alloc_context3(decoder));
  if (!impl->codec) throw std::bad_alloc();
  impl->codec->thread_count = DecoderThreads();
  if (avcodec_parameters_to_context(impl->codec.get(), parameters) < 0 ||
      avcodec_open2(impl->codec.get(), decoder, nullptr) < 0) {
    *error = OpenError::kNoDecoder;
    return nullptr;
  }
  impl->rotation = RotationDegrees(impl->stream);

  DecoderProperties properties;
  properties.width = parameters->width;
  properties.height = parameters->height;
  double fps = Seconds(impl->stream->avg_frame_rate);
  if (fps < kEpsZero) {
    fps = Seconds(av_guess_frame_rate(impl->format.get(), impl->stream, nullptr));
  }
  if (fps < kEpsZero) fps = 1.0 / Seconds(impl->stream->time_base);
  properties.fps = fps;
  long long count = impl->stream->nb_frames;
  if (count == 0) {
    double duration_s = static_cast<double>(impl->format->duration) / AV_TIME_BASE;
    if (duration_s < kEpsZero) {
      duration_s = static_cast<double>(impl->stream->duration) * Seconds(impl->stream->time_base);
    }
    const double estimate = std::floor(duration_s * fps + 0.5);
    count = std::isfinite(estimate) ? static_cast<long long>(estimate) : 0;
  }
  properties.frame_count = count;
  properties.codec = avcodec_get_name(parameters->codec_id);
  properties.text = parameters->codec_id == AV_CODEC_ID_ANSI;

  *error = OpenError::kNone;
  std::unique_ptr<LibavDecoder> decoder_object(new LibavDecoder(std::move(impl)));
  decoder_object->properties_ = std::move(properties);
  return decoder_object;
}

bool LibavDecoder::Read(Image* image, std::optional<double>* position_s) {
  if (!impl_->DecodeNext()) return false;
  *position_s = impl_->Position();
  if (!impl_->Convert(image, properties_)) {
    impl_->ended = true;
    return false;
  }
  return true;
}

}  // namespace avp::video
