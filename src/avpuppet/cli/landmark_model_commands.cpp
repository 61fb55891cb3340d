// avpuppet train-asm | select-landmark-frames | train-tracker | eval-tracker: the paper's
// tracker, an Active Shape Model trained on annotated images (landmarks/asm_model.h), and
// personal trackers trained on a speaker's videos (personal/), usable everywhere with
// --tracker asm|ert --tracker-model FILE.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/eval/landmark_eval.h"
#include "avpuppet/eval/tracker_comparison.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/landmarks/asm_model.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/personal/personal_tracker.h"
#include "avpuppet/personal/review_job.h"
#include "avpuppet/video/image_io.h"

namespace avp::cli {
namespace {

struct TrainAsmFlags {
  std::vector<std::string> dirs;
  std::string output;
  std::string profile = "2d";
  int levels = 3;
  bool quiet = false;
};

int RunTrainAsm(const TrainAsmFlags& f) {
  landmarks::AsmTrainingOptions options;
  options.profile = landmarks::ParseProfile(f.profile);
  options.levels = f.levels;
  options.detector_box_mean = landmarks::ErtModel::Load(landmarks::kDefaultErtModel).MeanShape();
  const std::vector<std::filesystem::path> dirs(f.dirs.begin(), f.dirs.end());
  const std::vector<eval::LabelledImage> images = eval::FindLabelledImages(dirs);
  // Every annotation is read (and checked) before any training, so a bad file stops the job
  // with its name instead of silently thinning the set.
  std::vector<Shape68> shapes;
  shapes.reserve(images.size());
  for (const eval::LabelledImage& image : images) shapes.push_back(io::ReadPts(image.pts));
  CheckWritable(f.output);
  const auto start = std::chrono::steady_clock::now();
  Progress progress("train-asm", f.quiet);
  const landmarks::AsmModel model = landmarks::TrainAsm(
      shapes,
      [&](int i) {
        progress.Update(i + 1, int(images.size()));
        return video::LoadImage(images[std::size_t(i)].image);
      },
      options);
  progress.Finish();
  landmarks::SaveAsmModel(f.output, model);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "trained a %s-profile ASM on %zu faces in %.1f s: %d levels, %d shape modes; wrote "
      "%s\n",
      landmarks::ProfileName(model.profile), shapes.size(), seconds, model.levels,
      int(model.modes.cols()), f.output.c_str());
  return 0;
}

struct TrainTrackerFlags {
  std::vector<std::string> videos;
  std::string output;
  std::string backend = "asm";
  double min_confidence = 0.5;
  bool no_denoise = false;
  int max_frames = 2000;
  double fps = 0.0;
  std::vector<std::string> corrections;
  int correction_weight = 1;
  bool quiet = false;
  TrackingFlags tracking;
};

struct SelectLandmarkFlags {
  std::vector<std::string> videos;
  std::string output;
  int count = 40;
  double doubtful_share = 0.5;
  double min_confidence = 0.5;
  double fps = 0.0;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunSelectLandmarkFrames(const SelectLandmarkFlags& f) {
  personal::ReviewJobOptions options;
  options.count = f.count;
  options.doubtful_share = f.doubtful_share;
  options.speaker.generic = f.tracking.ToOptions();
  options.speaker.min_confidence = f.min_confidence;
  options.speaker.resample_fps = f.fps;
  PassLines lines("select-landmark-frames", f.quiet);
  options.speaker.log = lines.Log();
  options.speaker.progress = lines.Passes();
  const personal::ReviewJobResult r = personal::SelectFramesForReview(f.videos, f.output, options);
  lines.Finish();
  int doubtful = 0;
  for (const personal::ReviewItem& item : r.review.items) doubtful += item.reason != "coverage";
  std::printf(
      "%d frames, %d with a face, %d doubtful (confidence < %.2f or model residual); chose %zu "
      "to review (%d doubtful, %zu for coverage); wrote %s (next: avpuppet annotate %s)\n",
      r.frames, r.faces, r.doubtful, f.min_confidence, r.review.items.size(), doubtful,
      r.review.items.size() - std::size_t(doubtful), f.output.c_str(), f.output.c_str());
  return 0;
}

int RunTrainTracker(const TrainTrackerFlags& f) {
  personal::PersonalTrackerOptions options;
  options.backend = f.backend;
  options.generic = f.tracking.ToOptions();
  options.min_confidence = f.min_confidence;
  options.denoise = !f.no_denoise;
  options.max_frames = f.max_frames;
  options.resample_fps = f.fps;
  options.corrections.assign(f.corrections.begin(), f.corrections.end());
  options.correction_weight = f.correction_weight;
  PassLines lines("train-tracker", f.quiet);
  options.log = lines.Log();
  options.progress = lines.Passes();
  CheckWritable(f.output);
  const personal::PersonalTrackerResult r =
      personal::TrainPersonalTracker(f.videos, f.output, options);
  lines.Finish();
  std::printf(
      "%d frames, %d with a face, %d trusted (confidence >= %.2f, residual test); trained "
      "a personal %s on %d%s in %.1f s; wrote %s (use --tracker %s --tracker-model %s)\n",
      r.frames, r.faces, r.trusted, f.min_confidence, f.backend.c_str(), r.used,
      options.denoise ? " denoised frames" : " frames", r.seconds, f.output.c_str(),
      f.backend.c_str(), f.output.c_str());
  if (!f.corrections.empty())
    std::printf(
        "  reviewed by a person: %d corrected, %d accepted (each counted %d times), %d "
        "rejected\n",
        r.corrected, r.accepted, f.correction_weight, r.rejected);
  return 0;
}

struct EvalTrackerFlags {
  std::vector<std::string> clips;
  TrackingFlags tracking;
};

int RunEvalTracker(const EvalTrackerFlags& f) {
  const std::vector<std::filesystem::path> clips(f.clips.begin(), f.clips.end());
  PassLines lines("eval-tracker", false);
  const eval::TrackerComparison c = eval::CompareTrackers(clips, tracking::TrackingOptions{},
                                                          f.tracking.ToOptions(), lines.Passes());
  lines.Finish();
  std::printf("%d clips, %d frames with a face from both\n", c.clips, c.frames);
  std::printf("  agreement with the generic tracker  mean NME %.4f\n", c.agreement);
  std::printf(
      "  jitter in the leading silences (%d frame pairs), mean landmark movement / eye "
      "distance:\n    generic %.4f   %s %.4f   (%.2fx)\n",
      c.still_frames, c.jitter_a, f.tracking.tracker.c_str(), c.jitter_b,
      c.jitter_b / std::max(c.jitter_a, 1e-12));
  std::printf("  tracking time: generic %.1f s, %s %.1f s\n", c.seconds_a,
              f.tracking.tracker.c_str(), c.seconds_b);
  return 0;
}

}  // namespace

Command RegisterTrainTracker(CLI::App& app) {
  auto f = std::make_shared<TrainTrackerFlags>();
  CLI::App* c = app.add_subcommand(
      "train-tracker",
      "Train a personal landmark tracker on a speaker's videos, labelled by the generic tracker");
  c->add_option("videos", f->videos, "Videos of the speaker")->required();
  c->add_option("-o,--output", f->output, "Tracker model to write")->required();
  c->add_option("--backend", f->backend, "asm (Active Shape Model) or ert (dlib's trainer)")
      ->capture_default_str();
  c->add_option("--min-confidence", f->min_confidence, "Tracking confidence a frame needs")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("--no-denoise", f->no_denoise,
              "Train on the tracked landmarks as they are, not on the articulatory model's "
              "reconstruction");
  c->add_option("--max-frames", f->max_frames, "Train on at most this many frames, evenly spaced")
      ->capture_default_str()
      ->check(CLI::Range(50, 100000));
  c->add_option("--fps", f->fps, "Resample the videos to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--corrections", f->corrections,
                "Landmark review folders (select-landmark-frames, then annotate): train on their "
                "corrected and accepted frames, leave out the rejected ones")
      ->check(CLI::ExistingDirectory);
  c->add_option("--correction-weight", f->correction_weight,
                "Each reviewed frame counts as this many frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunTrainTracker(*f); };
}

Command RegisterSelectLandmarkFrames(CLI::App& app) {
  auto f = std::make_shared<SelectLandmarkFlags>();
  CLI::App* c = app.add_subcommand(
      "select-landmark-frames",
      "Pick the frames of a speaker's videos a person should check before train-tracker: the "
      "generic tracker's doubtful ones and a spread of the rest (then: avpuppet annotate DIR)");
  c->add_option("videos", f->videos, "Videos of the speaker")->required();
  c->add_option("-o,--output", f->output, "Review folder to create (must be new or empty)")
      ->required();
  c->add_option("--count", f->count, "Frames to review")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  c->add_option("--doubtful-share", f->doubtful_share,
                "At most this share of them doubtful (low confidence or model residual), the rest "
                "a spread of the speaker's shapes")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--min-confidence", f->min_confidence, "Tracking confidence a trusted frame needs")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--fps", f->fps, "Resample the videos to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunSelectLandmarkFrames(*f); };
}

Command RegisterEvalTracker(CLI::App& app) {
  auto f = std::make_shared<EvalTrackerFlags>();
  CLI::App* c = app.add_subcommand(
      "eval-tracker",
      "Compare a tracker (the tracking flags) with the generic one on GRID clips: agreement and "
      "jitter where the face is still");
  c->add_option("clips", f->clips, "GRID videos with their .align beside them")->required();
  f->tracking.Add(*c);
  return [f] { return RunEvalTracker(*f); };
}

Command RegisterTrainAsm(CLI::App& app) {
  auto f = std::make_shared<TrainAsmFlags>();
  CLI::App* c = app.add_subcommand(
      "train-asm", "Train an Active Shape Model (the paper's tracker) on images with .pts files");
  c->add_option("dirs", f->dirs, "Folders of images with 68-point .pts annotations")->required();
  c->add_option("-o,--output", f->output, "ASM model file to write")->required();
  c->add_option("--profile", f->profile,
                "Profile models: 2d (gradients in a square) or 1d (along "
                "the contour normal)")
      ->capture_default_str();
  c->add_option("--levels", f->levels, "Pyramid levels")
      ->capture_default_str()
      ->check(CLI::Range(1, 5));
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  return [f] { return RunTrainAsm(*f); };
}

}  // namespace avp::cli
