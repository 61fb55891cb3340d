#include "avpuppet/video/audio_io.h"

#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::video {
namespace fs = std::filesystem;

namespace {

struct StreamStarts {
  std::optional<double> audio, video;  // start times of the first audio / video stream
  int sample_rate = 0;                 // of the first audio stream
};

// One ffprobe call: "codec_type=audio|sample_rate=44100|start_time=0.000000" per stream.
StreamStarts ProbeStarts(const fs::path& path) {
  const ProgramResult r =
      RunProgram({"ffprobe", "-v", "error", "-show_entries",
                  "stream=codec_type,sample_rate,start_time", "-of", "compact=p=0", path.string()});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot read (" + r.last_error_line + ")");
  StreamStarts starts;
  std::size_t pos = 0;
  while (pos < r.out.size()) {
    std::size_t nl = r.out.find('\n', pos);
    if (nl == std::string::npos) nl = r.out.size();
    const std::string line = r.out.substr(pos, nl - pos);
    pos = nl + 1;
    std::string type;
    double start = 0.0;
    int rate = 0;
    std::size_t field = 0;
    while (field < line.size()) {
      std::size_t bar = line.find('|', field);
      if (bar == std::string::npos) bar = line.size();
      const std::string item = line.substr(field, bar - field);
      field = bar + 1;
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      try {
        if (key == "codec_type") type = value;
        if (key == "start_time") start = std::stod(value);
        if (key == "sample_rate") rate = std::stoi(value);
      } catch (const std::exception&) {
        // "N/A"
      }
    }
    if (type == "audio" && !starts.audio) starts.audio = start, starts.sample_rate = rate;
    if (type == "video" && !starts.video) starts.video = start;
  }
  return starts;
}

}  // namespace

std::optional<AudioTrack> DecodeAudio(const fs::path& path) {
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": no such file");
  AudioTrack track;
  const StreamStarts starts = ProbeStarts(path);
  if (!starts.audio) return std::nullopt;
  track.sample_rate = starts.sample_rate;
  if (track.sample_rate <= 0)
    throw std::runtime_error(path.string() + ": the audio stream has no sample rate");
  track.start_s = *starts.audio - starts.video.value_or(*starts.audio);
  const ProgramResult r =
      RunProgram({"ffmpeg", "-nostdin", "-v", "error", "-i", path.string(), "-map", "0:a:0", "-ac",
                  "1", "-f", "f32le", "-acodec", "pcm_f32le", "pipe:1"});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot decode the audio (" + r.last_error_line +
                             ")");
  track.samples.resize(r.out.size() / sizeof(float));
  std::memcpy(track.samples.data(), r.out.data(), track.samples.size() * sizeof(float));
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
