#include "avpuppet/video/audio_io.h"

#include <cstdint>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/libav_decoder.h"
#include "avpuppet/video/libav_handles.h"

namespace avp::video {
namespace fs = std::filesystem;

namespace {

// Seconds of a stream timestamp; 0 where the stream has none (ffprobe's "N/A").
double StartSeconds(const AVStream* stream) {
  return stream->start_time == AV_NOPTS_VALUE ? 0.0
                                              : stream->start_time * av_q2d(stream->time_base);
}

// The first stream of `type` in index order (ffmpeg's -map 0:a:0), or -1.
int FirstStream(const AVFormatContext* format, AVMediaType type) {
  for (unsigned i = 0; i < format->nb_streams; ++i)
    if (format->streams[i]->codecpar->codec_type == type) return static_cast<int>(i);
  return -1;
}

// Converts each decoded frame to mono float at the stream's rate, as `ffmpeg -ac 1 -f f32le`
// does: libswresample with its default downmix matrix.
class MonoConverter {
 public:
  MonoConverter(const AVCodecContext& codec, const fs::path& path) : path_(path) {
    AVChannelLayout in_layout{};  // zeroed: av_channel_layout_copy frees what dst holds first
    if (codec.ch_layout.order == AV_CHANNEL_ORDER_UNSPEC)
      av_channel_layout_default(&in_layout, codec.ch_layout.nb_channels);  // as ffmpeg guesses
    else if (av_channel_layout_copy(&in_layout, &codec.ch_layout) < 0)
      throw std::bad_alloc();
    AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;  // (FFmpeg 5.1 takes it non-const)
    SwrContext* raw = nullptr;
    const int made =
        swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, codec.sample_rate, &in_layout,
                            codec.sample_fmt, codec.sample_rate, 0, nullptr);
    av_channel_layout_uninit(&in_layout);
    swr_.reset(raw);
    if (made < 0 || swr_init(swr_.get()) < 0)
      throw std::runtime_error(path_.string() + ": cannot convert its audio to mono");
  }

  // Appends the frame's samples (or, with null, what the converter still holds).
  void Append(const AVFrame* frame, std::vector<float>& out) {
    const int in_count = frame ? frame->nb_samples : 0;
    const int room = swr_get_out_samples(swr_.get(), in_count);
    if (room <= 0) return;
    const std::size_t at = out.size();
    out.resize(at + std::size_t(room));
    auto* dst = reinterpret_cast<std::uint8_t*>(out.data() + at);
    const int n = swr_convert(
        swr_.get(), &dst, room,
        frame ? const_cast<const std::uint8_t**>(frame->extended_data) : nullptr, in_count);
    if (n < 0) throw std::runtime_error(path_.string() + ": cannot convert its audio to mono");
    out.resize(at + std::size_t(n));
  }

 private:
  fs::path path_;
  libav::SwrPtr swr_;
};

}  // namespace

std::optional<AudioTrack> DecodeAudio(const fs::path& path) {
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": no such file");
  QuietFfmpegLogs();
  AVFormatContext* raw_format = nullptr;
  if (avformat_open_input(&raw_format, path.c_str(), nullptr, nullptr) < 0)
    throw std::runtime_error(path.string() + ": cannot read (not a media file FFmpeg knows)");
  const libav::FormatPtr format(raw_format);
  if (avformat_find_stream_info(format.get(), nullptr) < 0)
    throw std::runtime_error(path.string() + ": cannot read its streams");
  const int audio = FirstStream(format.get(), AVMEDIA_TYPE_AUDIO);
  if (audio < 0) return std::nullopt;
  const AVStream* stream = format->streams[audio];
  AudioTrack track;
  track.sample_rate = stream->codecpar->sample_rate;
  if (track.sample_rate <= 0)
    throw std::runtime_error(path.string() + ": the audio stream has no sample rate");
  const int video = FirstStream(format.get(), AVMEDIA_TYPE_VIDEO);
  track.start_s = StartSeconds(stream) -
                  (video >= 0 ? StartSeconds(format->streams[video]) : StartSeconds(stream));

  const AVCodec* decoder = avcodec_find_decoder(stream->codecpar->codec_id);
  libav::CodecPtr codec(avcodec_alloc_context3(decoder));
  if (!decoder || !codec || avcodec_parameters_to_context(codec.get(), stream->codecpar) < 0 ||
      avcodec_open2(codec.get(), decoder, nullptr) < 0)
    throw std::runtime_error(path.string() + ": cannot decode the audio (no decoder for " +
                             avcodec_get_name(stream->codecpar->codec_id) + ")");
  MonoConverter converter(*codec, path);
  const libav::PacketPtr packet(av_packet_alloc());
  const libav::FramePtr frame(av_frame_alloc());
  if (!packet || !frame) throw std::bad_alloc();
  // Like the ffmpeg program, a packet that does not decode is skipped, not the end.
  long long decoded = 0, failed = 0;
  const auto drain = [&] {
    while (avcodec_receive_frame(codec.get(), frame.get()) == 0) {
      converter.Append(frame.get(), track.samples);
      decoded += frame->nb_samples;
      av_frame_unref(frame.get());
    }
  };
  while (av_read_frame(format.get(), packet.get()) >= 0) {
    if (packet->stream_index == audio) {
      if (avcodec_send_packet(codec.get(), packet.get()) < 0) ++failed;
      drain();
    }
    av_packet_unref(packet.get());
  }
  avcodec_send_packet(codec.get(), nullptr);
  drain();
  converter.Append(nullptr, track.samples);
  if (decoded == 0 && failed > 0)
    throw std::runtime_error(path.string() + ": cannot decode the audio (" +
                             std::to_string(failed) + " packets, none decoded)");
  return track;
}

void WriteWav(const fs::path& path, int sample_rate, const std::vector<float>& samples) {
  const auto u32 = [](std::string& s, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
  };
  const auto u16 = [](std::string& s, std::uint16_t v) {
    s.push_back(char(v & 0xff));
    s.push_back(char(v >> 8));
  };
  const std::uint32_t data_bytes = std::uint32_t(samples.size() * sizeof(float));
  std::string out;
  out.reserve(44 + data_bytes);
  out += "RIFF";
  u32(out, 36 + data_bytes);
  out += "WAVEfmt ";
  u32(out, 16);
  u16(out, 3);  // IEEE float
  u16(out, 1);  // mono
  u32(out, std::uint32_t(sample_rate));
  u32(out, std::uint32_t(sample_rate) * 4);
  u16(out, 4);
  u16(out, 32);
  out += "data";
  u32(out, data_bytes);
  const std::size_t header = out.size();
  out.resize(header + data_bytes);
  std::memcpy(out.data() + header, samples.data(), data_bytes);  // little-endian host
  WriteFileAtomically(path, out);
}

void MuxAudio(const fs::path& video, const fs::path& audio, int audio_sample_rate,
              const fs::path& output, const MuxOptions& options) {
  const int cutoff = options.audio_cutoff_hz > 0 ? options.audio_cutoff_hz : audio_sample_rate / 2;
  const fs::path partial = PartialPath(output);
  const ProgramResult r = RunProgram({"ffmpeg",
                                      "-nostdin",
                                      "-v",
                                      "error",
                                      "-y",
                                      "-i",
                                      video.string(),
                                      "-i",
                                      audio.string(),
                                      "-map",
                                      "0:v:0",
                                      "-map",
                                      "1:a:0",
                                      "-c:v",
                                      "copy",
                                      "-c:a",
                                      "aac",
                                      "-b:a",
                                      std::to_string(options.audio_bitrate),
                                      "-cutoff",
                                      std::to_string(cutoff),
                                      "-movflags",
                                      "+faststart",
                                      "-f",
                                      "mp4",
                                      partial.string()});
  if (r.status != 0) {
    DiscardPartial(partial);
    throw std::runtime_error(output.string() + ": ffmpeg failed to mux the audio (" +
                             r.last_error_line + ")");
  }
  CommitPartial(partial, output);
}

}  // namespace avp::video
