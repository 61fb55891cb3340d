#include "avpuppet/video/ffprobe.h"

#include <stdexcept>

#include "avpuppet/video/child_process.h"

namespace avp::video {
namespace fs = std::filesystem;

ProgramResult RunProgram(const std::vector<std::string>& args) {
  ChildProcess child(
      args, {.in = ChildStream::kNull, .out = ChildStream::kPipe, .err = ChildStream::kPipe});
  ProgramResult result;
  std::string err;
  child.ReadOutputs(&result.out, &err);
  result.status = child.Wait();
  result.last_error_line = LastLine(err);
  return result;
}

std::optional<AudioStream> ProbeAudio(const fs::path& path) {
  const ProgramResult r =
      RunProgram({"ffprobe", "-v", "error", "-select_streams", "a:0", "-show_entries",
                  "stream=codec_name,duration", "-of", "csv=p=0", path.string()});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot read audio (" + r.last_error_line + ")");
  const std::string line = LastLine(r.out);
  if (line.empty()) return std::nullopt;
  AudioStream stream;
  const std::size_t comma = line.find(',');
  stream.codec = line.substr(0, comma);
  if (comma != std::string::npos) {
    try {
      stream.duration_s = std::stod(line.substr(comma + 1));
    } catch (const std::exception&) {
      stream.duration_s = 0.0;  // "N/A"
    }
  }
  return stream;
}

double ProbeVideoDuration(const fs::path& path) {
  const ProgramResult r = RunProgram({"ffprobe", "-v", "error", "-show_entries", "format=duration",
                                      "-of", "csv=p=0", path.string()});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot read (" + r.last_error_line + ")");
  try {
    return std::stod(LastLine(r.out));
  } catch (const std::exception&) {
    throw std::runtime_error(path.string() + ": no duration");
  }
}

}  // namespace avp::video
