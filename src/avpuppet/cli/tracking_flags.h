// Command-line flags shared by every subcommand that tracks faces.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "avpuppet/core/pass_progress.h"

#include "avpuppet/tracking/track_video.h"

namespace avp::cli {

struct TrackingFlags {
  std::string detector = "hog+haar";
  std::string face = "largest";
  std::string tracker = "ert";
  std::string tracker_model = landmarks::kDefaultErtModel;
  int hog_upsample = 0;
  std::string haar_cascade = detection::HaarOptions{}.cascade.string();
  int redetect_every = 0;
  int verify_every = 5;
  double loss_score = -1.0;

  void Add(CLI::App& command);
  // Throws std::invalid_argument with a one-line message for bad values.
  tracking::TrackingOptions ToOptions() const;
};

// Creates the folder `path` will be written in, if it has one.
void CreateParent(const std::filesystem::path& path);
// CreateParent, then creates and removes the output's temporary file: an output that cannot be
// written fails here, before any work, with the file's name.
void CheckWritable(const std::filesystem::path& path);
// Throws std::invalid_argument (one line) unless the video output's name is one the encoder
// writes (video::CheckVideoOutputName: .mp4, .mov, .mkv): before any work, not after it.
void CheckVideoOutput(const std::filesystem::path& path);

// Progress to stderr, rewritten in place, at most every 0.2 s: frames done (of how many, when
// known), the rate since the first update and the time left; silent when quiet or when stderr
// is not a terminal.
class Progress {
 public:
  Progress(std::string label, bool quiet);
  void Update(int done, int total);  // total <= 0: unknown
  void Finish();
  // A tracking pass's frame callback that updates this progress line (`total` frames, <= 0:
  // unknown) and never stops the pass.
  tracking::FrameCallback Frames(int total);

 private:
  std::string label_;
  bool enabled_;
  double start_ = -1.0;
  double last_ = -1.0;
  bool printed_ = false;
};

// The progress lines of a library job that makes several passes over frames (avp::PassProgress):
// each pass its own line, labelled "COMMAND: PASS", finished when the next pass starts, when
// the job logs a line (so that a log line never lands inside a progress line) and at the end.
// The job must not outlive this object.
class PassLines {
 public:
  PassLines(std::string command, bool quiet);
  ~PassLines();  // Finish(): an error the job throws starts on a line of its own
  PassLines(const PassLines&) = delete;
  PassLines& operator=(const PassLines&) = delete;

  PassProgress Passes();
  // The job's log: the message on its own line; null when quiet.
  std::function<void(const std::string& message)> Log();
  void Finish();

 private:
  std::string command_;
  bool quiet_;
  std::string pass_;
  std::optional<Progress> line_;
};

// The number of frames a video input will give at `fps` (0: its own rate), for a progress line;
// -1 when it is not a video or not known.
int FrameCountOf(const std::string& input, double fps = 0.0);

}  // namespace avp::cli
