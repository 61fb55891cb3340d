// The avatar flags that render, puppet and eval-transfer share: the avatar, its mapping and
// the manipulations, and (render, puppet) the look of the video.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <utility>
#include <vector>

#include "avpuppet/avatar/controls.h"
#include "avpuppet/puppet/render_job.h"

namespace avp::cli {

// --delay, --scale and --freeze, as render, puppet, eval-transfer and stimuli take them, and
// what they give (throws std::invalid_argument, one line, for a bad value).
struct ManipulationFlags {
  std::vector<std::string> delays, scales, freezes;
  void Add(CLI::App& c);
  avatar::Manipulations ToManipulations() const;
};

// --audio-offset ("40ms", "-0.04s"), as render, puppet and stimuli take it; seconds, 0 when
// not given (throws std::invalid_argument without its unit).
void AddAudioOffset(CLI::App& c, std::string* offset);
double AudioOffsetSeconds(const std::string& offset);

// The manipulations and the sound's offset as the commands echo them: "jaw1 +80 ms (after the
// sound), lips2 x0.5, the whole sound +200 ms (after the picture)"; "none" without any.
std::string DescribeManipulations(const avatar::Manipulations& manipulations,
                                  double audio_offset_s);

struct AvatarFlags {
  std::string view = "front";
  std::string size = "720x576";
  std::string background;
  std::string avatar;
  std::string mapping;
  std::vector<std::string> gains;
  ManipulationFlags manipulations;
  std::string backend = "auto";
  int msaa = 0;
  bool side_by_side = false;
  bool frame_like_speaker = false;
  bool likeness = false;
  bool plain_face = false;
  double fps = 0.0;
  std::string audio_offset;  // "40ms", "-0.04s"
  bool quiet = false;
  CLI::Option* size_option = nullptr;

  // Every flag: the look of the video and AddDriving's.
  void Add(CLI::App& c);
  // --avatar, --plain-face, --likeness, --mapping, --gain, --delay, --scale, --freeze,
  // --backend, --msaa and -q.
  void AddDriving(CLI::App& c);
  // Throws std::invalid_argument (one line) for bad values; loads the avatar last.
  puppet::RenderJobOptions ToOptions() const;
};

// --size's WIDTHxHEIGHT (even sides, 16..8192). Throws std::invalid_argument (one line, naming
// `flag`).
std::pair<int, int> ParseFrameSize(const std::string& size, const std::string& flag = "--size");

// --avatar and --plain-face, as render, puppet, eval-transfer and stimuli take them.
void AddAvatarChoice(CLI::App& c, std::string* avatar, bool* plain_face);
// puppet::ChooseAvatar for those two flags.
puppet::AvatarChoice ChooseAvatar(const std::string& avatar, bool plain_face);

// The avatar's notice (targets it lacks, the built-in head in place of a missing file), if any,
// on stderr: printed after the job, so that an error stays the only line.
void AvatarNotice(const puppet::RenderJobOptions& options);

}  // namespace avp::cli
