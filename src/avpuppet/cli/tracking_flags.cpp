#include "avpuppet/cli/tracking_flags.h"

#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/video_source.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

namespace avp::cli {

void TrackingFlags::Add(CLI::App& c) {
  // One section of each command's --help, the same in every command that tracks.
  constexpr const char* kGroup = "Face tracking (the same in every command that tracks)";
  c.add_option("--detector", detector, "Face detector: hog, haar or hog+haar (HOG, Haar fallback)")
      ->capture_default_str()
      ->group(kGroup);
  c.add_option("--face", face,
               "Which face to follow: largest, leftmost, rightmost, or X,Y (nearest that pixel)")
      ->capture_default_str()
      ->group(kGroup);
  c.add_option("--haar-cascade", haar_cascade, "OpenCV Haar cascade file for the haar detector")
      ->capture_default_str()
      ->group(kGroup);
  c.add_option(
       "--tracker", tracker,
       "Landmark tracker backend: ert (dlib's model) or asm (needs --tracker-model from train-asm)")
      ->capture_default_str()
      ->group(kGroup);
  c.add_option("--tracker-model", tracker_model, "Landmark model file")
      ->capture_default_str()
      ->group(kGroup);
  c.add_option("--hog-upsample", hog_upsample, "Double the image N times before HOG (small faces)")
      ->capture_default_str()
      ->group(kGroup)
      ->check(CLI::Range(0, 3));
  c.add_option("--redetect-every", redetect_every,
               "Run the detector every N frames even while tracking (0: only on loss)")
      ->capture_default_str()
      ->group(kGroup)
      ->check(CLI::NonNegativeNumber);
  c.add_option("--verify-every", verify_every,
               "Run the appearance (loss) test every N tracked frames")
      ->capture_default_str()
      ->group(kGroup)
      ->check(CLI::PositiveNumber);
  c.add_option("--loss-score", loss_score,
               "Verifier SVM margin below which the face counts as lost")
      ->capture_default_str()
      ->group(kGroup);
}

tracking::TrackingOptions TrackingFlags::ToOptions() const {
  tracking::TrackingOptions o;
  o.detector.backend = detection::ParseDetectorBackend(detector);
  o.detector.hog.upsample = hog_upsample;
  o.detector.haar.cascade = haar_cascade;
  o.landmarks.backend = tracker;
  o.landmarks.model = tracker_model;
  o.tracker.face = detection::FaceChoice::Parse(face);
  o.tracker.redetect_interval = redetect_every;
  o.tracker.verify_interval = verify_every;
  o.tracker.loss_score = loss_score;
  return o;
}

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), enabled_(!quiet && isatty(STDERR_FILENO)) {}

void Progress::Update(int done, int total) {
  if (!enabled_) return;
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (start_ < 0) start_ = now;
  if (now - last_ < 0.2 && done != total) return;
  last_ = now;
  printed_ = true;
  const double elapsed = now - start_;
  char rate[48] = "";
  if (elapsed > 0.05 && done > 0)
    std::snprintf(rate, sizeof rate, ", %.0f frames/s", done / elapsed);
  if (total > 0) {
    char left[48] = "";
    if (elapsed > 0.05 && done > 0 && done < total)
      std::snprintf(left, sizeof left, ", %.0f s left", (total - done) * elapsed / done);
    std::fprintf(stderr, "\r%s: %d/%d frames (%d%%)%s%s\033[K", label_.c_str(), done, total,
                 100 * done / total, rate, left);
  } else {
    std::fprintf(stderr, "\r%s: %d frames%s\033[K", label_.c_str(), done, rate);
  }
  std::fflush(stderr);
}

tracking::FrameCallback Progress::Frames(int total) {
  return [this, total](const Frame& frame, const TrackRecord&) {
    Update(frame.index + 1, total);
    return true;
  };
}

int FrameCountOf(const std::string& input, double fps) {
  if (articulatory::ClassifyInput(input) != articulatory::InputKind::kVideo) return -1;
  video::SourceOptions source;
  source.path = input;
  source.resample_fps = fps;
  return video::ExpectedFrames(source);
}

void Progress::Finish() {
  if (printed_) std::fprintf(stderr, "\n");
  printed_ = false;
}

void CreateParent(const std::filesystem::path& path) {
  if (!path.empty() && !path.parent_path().empty())
    std::filesystem::create_directories(path.parent_path());
}

void CheckVideoOutput(const std::filesystem::path& path) {
  if (const std::string error = video::CheckVideoOutputName(path); !error.empty())
    throw std::invalid_argument(error);
}

void CheckWritable(const std::filesystem::path& path) {
  CreateParent(path);
  AtomicFileWriter probe(path);  // removed again when it goes out of scope
}

PassLines::PassLines(std::string command, bool quiet)
    : command_(std::move(command)), quiet_(quiet) {}

PassLines::~PassLines() { Finish(); }

PassProgress PassLines::Passes() {
  return [this](const std::string& pass, int done, int total) {
    if (!line_ || pass != pass_) {
      Finish();
      pass_ = pass;
      line_.emplace(command_ + ": " + pass, quiet_);
    }
    line_->Update(done, total);
  };
}

std::function<void(const std::string&)> PassLines::Log() {
  if (quiet_) return {};
  return [this](const std::string& message) {
    Finish();
    std::fprintf(stderr, "%s\n", message.c_str());
  };
}

void PassLines::Finish() {
  if (line_) line_->Finish();
  line_.reset();
}

}  // namespace avp::cli
