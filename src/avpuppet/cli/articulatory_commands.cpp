// avpuppet train-model | params | eval-closures: landmarks -> the speaker's articulatory model
// -> per-frame pose and speech parameters, and the check that lips close on bilabials.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/cli/articulatory_commands.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/model_flags.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/eval/closure_eval.h"
#include "avpuppet/io/grid_align.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/io/table_sidecar.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/puppet/render_job.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;
using articulatory::ArticulatoryModel;

// The inputs' landmarks, tracking videos with one tracker created on first need.
struct InputLoader {
  const TrackingFlags& tracking;
  double fps = 0.0;
  bool quiet = false;
  std::unique_ptr<tracking::FaceTracker> tracker;

  articulatory::LandmarkInput Load(const std::string& path,
                                   const tracking::FrameCallback& on_frame = {}) {
    tracking::TrackVideoOptions options;
    options.source.path = path;
    options.source.resample_fps = fps;
    if (articulatory::ClassifyInput(path) == articulatory::InputKind::kVideo) {
      if (std::string error = options.source.Check(); !error.empty())
        throw std::invalid_argument(error);
      if (!tracker) tracker = tracking::CreateFaceTracker(tracking.ToOptions());
      if (!quiet) std::fprintf(stderr, "tracking %s\n", path.c_str());
    }
    // A progress line unless the caller watches the frames itself.
    Progress progress("tracking " + path, quiet);
    articulatory::LandmarkInput input = articulatory::LoadLandmarkInput(
        path, options, tracker.get(),
        on_frame ? on_frame : progress.Frames(FrameCountOf(path, fps)));
    progress.Finish();
    const auto found = std::count_if(input.records.begin(), input.records.end(),
                                     [](const TrackRecord& r) { return r.success; });
    if (found == 0) throw std::runtime_error("no face in any frame of " + path);
    return input;
  }
};

// What a folder's videos are called (train-prior's talker folders, eval-closures' clips).
constexpr const char* kVideoExtensions[] = {".mpg", ".mp4", ".avi", ".mov", ".mkv", ".webm"};
constexpr const char* kTableExtensions[] = {".csv"};

articulatory::FitOptions FitFlags(double bound, double prior) {
  articulatory::FitOptions options;
  options.bound = bound;
  options.prior_weight = prior;
  return options;
}

// ---------------------------------------------------------------------------------------------
struct TrainModelFlags {
  std::vector<std::string> inputs;
  std::string output;
  std::string speaker;
  std::string prior;  // a prior file; empty: the built-in one
  bool no_prior = false;
  double outlier_z = articulatory::TrainingOptions{}.outlier_z;
  double fps = 0.0;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunTrainModel(const TrainModelFlags& f) {
  if (f.no_prior && !f.prior.empty())
    throw std::invalid_argument("--no-prior and --generic-prior contradict each other");
  CheckWritable(f.output);  // before any tracking
  InputLoader loader{f.tracking, f.fps, f.quiet, nullptr};
  std::vector<articulatory::LandmarkInput> inputs;
  for (const std::string& path : f.inputs) inputs.push_back(loader.Load(path));
  articulatory::TrainingOptions options;
  options.speaker = f.speaker;
  options.inputs = f.inputs;
  options.outlier_z = f.outlier_z;
  std::optional<articulatory::GenericPrior> prior;
  if (!f.prior.empty()) prior = articulatory::LoadPrior(f.prior);
  articulatory::PriorChoice choice;
  choice.prior = prior ? &*prior : nullptr;
  if (f.no_prior) choice.use = articulatory::PriorUse::kNever;
  const ArticulatoryModel model =
      articulatory::CalibrateSpeaker(articulatory::SuccessfulShapes(inputs), options, choice);
  articulatory::SaveModel(f.output, model);
  if (!model.provenance.adapted_from.empty())
    std::printf("adapted from %s\n", model.provenance.adapted_from.c_str());
  std::printf("%s", articulatory::FormatVarianceReport(model).c_str());
  std::fflush(stdout);
  if (!f.quiet) std::fprintf(stderr, "wrote %s\n", f.output.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
struct TrainPriorFlags {
  std::vector<std::string> talkers;
  std::string output;
  double strength = articulatory::kDefaultPriorStrength;
  double fps = 0.0;
  bool quiet = false;
  TrackingFlags tracking;
};

bool IsVideoFile(const fs::path& path) {
  return std::find(std::begin(kVideoExtensions), std::end(kVideoExtensions),
                   path.extension().string()) != std::end(kVideoExtensions);
}

// A talker's inputs: a folder's videos (sorted), or the argument itself (a video, a landmark
// table, a folder of .pts files or of images).
std::vector<std::string> TalkerInputs(const std::string& talker) {
  std::vector<std::string> videos;
  if (fs::is_directory(talker)) {
    for (const auto& entry : fs::directory_iterator(talker))
      if (entry.is_regular_file() && IsVideoFile(entry.path()))
        videos.push_back(entry.path().string());
    std::sort(videos.begin(), videos.end());
  } else if (!fs::exists(talker)) {
    throw std::invalid_argument(talker + ": no such file or folder");
  }
  return videos.empty() ? std::vector<std::string>{talker} : videos;
}

int RunTrainPrior(const TrainPriorFlags& f) {
  CheckWritable(f.output);  // before any tracking
  InputLoader loader{f.tracking, f.fps, f.quiet, nullptr};
  std::vector<articulatory::TalkerShapes> talkers;
  for (const std::string& talker : f.talkers) {
    articulatory::TalkerShapes& t = talkers.emplace_back();
    t.name = fs::path(talker).filename().empty() ? fs::path(talker).parent_path().stem().string()
                                                 : fs::path(talker).stem().string();
    t.inputs = TalkerInputs(talker);
    std::vector<articulatory::LandmarkInput> inputs;
    for (const std::string& path : t.inputs) inputs.push_back(loader.Load(path));
    t.shapes = articulatory::SuccessfulShapes(inputs);
  }
  articulatory::GenericPrior prior = articulatory::BuildGenericPrior(talkers);
  prior.strength = f.strength;
  prior.rebuild = "avpuppet train-prior";
  for (const std::string& talker : f.talkers) prior.rebuild += " " + talker;
  prior.rebuild += " -o " + f.output;
  if (f.strength != articulatory::kDefaultPriorStrength)
    prior.rebuild += " --strength " + std::to_string(f.strength);
  articulatory::SavePrior(f.output, prior);
  for (const articulatory::PriorTalker& t : prior.talkers)
    std::printf("  %-24s %6d frames from %zu input%s\n", t.name.c_str(), t.frames, t.inputs.size(),
                t.inputs.size() == 1 ? "" : "s");
  std::printf("%s\n", prior.Describe().c_str());
  std::fflush(stdout);
  if (!f.quiet) std::fprintf(stderr, "wrote %s\n", f.output.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
struct ClosureFlags {
  std::string dir;
  std::string tracks;
  ModelFlags model;
  double range_fraction = eval::ClosureOptions{}.range_fraction;
  bool quiet = false;
  TrackingFlags tracking;
};

std::optional<fs::path> FindBeside(const fs::path& dir, const std::string& stem,
                                   std::span<const char* const> extensions) {
  for (const char* ext : extensions)
    if (fs::path candidate = dir / (stem + ext); fs::exists(candidate)) return candidate;
  return std::nullopt;
}

int RunEvalClosures(const ClosureFlags& f) {
  if (!fs::is_directory(f.dir)) throw std::invalid_argument(f.dir + " is not a folder");
  std::vector<fs::path> aligns;
  for (const auto& entry : fs::directory_iterator(f.dir))
    if (entry.path().extension() == ".align") aligns.push_back(entry.path());
  std::sort(aligns.begin(), aligns.end());
  if (aligns.empty()) throw std::invalid_argument("no .align files in " + f.dir);

  InputLoader loader{f.tracking, 0.0, true, nullptr};
  std::vector<eval::AlignedClip> clips;
  Progress progress("eval-closures", f.quiet);
  for (const fs::path& align : aligns) {
    const std::string stem = align.stem().string();
    std::optional<fs::path> source = f.tracks.empty()
                                         ? FindBeside(f.dir, stem, kVideoExtensions)
                                         : FindBeside(f.tracks, stem, kTableExtensions);
    if (!source) {
      if (!f.quiet)
        std::fprintf(stderr, "skipping %s: no %s beside it\n", align.c_str(),
                     f.tracks.empty() ? "video" : "landmark CSV");
      continue;
    }
    eval::AlignedClip& clip = clips.emplace_back();
    clip.name = stem;
    clip.words = io::ReadGridAlign(align);
    clip.track = loader.Load(source->string()).records;
    progress.Update(static_cast<int>(clips.size()), static_cast<int>(aligns.size()));
  }
  progress.Finish();
  if (clips.empty()) throw std::runtime_error("no clip in " + f.dir + " has a video and an .align");

  const ModelChoice choice = f.model.Load();
  ArticulatoryModel model;
  if (choice.model) {
    model = *choice.model;
  } else {
    std::vector<Shape68> shapes;
    for (const eval::AlignedClip& clip : clips)
      for (const TrackRecord& r : clip.track)
        if (r.success) shapes.push_back(r.landmarks);
    articulatory::TrainingOptions options;
    options.speaker = fs::path(f.dir).filename().string();
    model = articulatory::CalibrateSpeaker(shapes, options, choice.calibration());
    std::printf("speaker model calibrated on the clips themselves%s\n%s",
                model.provenance.adapted_from.empty()
                    ? ""
                    : (", adapted from " + model.provenance.adapted_from).c_str(),
                articulatory::FormatVarianceReport(model).c_str());
  }
  eval::ClosureOptions options;
  options.range_fraction = f.range_fraction;
  std::printf("%s",
              eval::FormatClosureReport(eval::EvaluateClosures(model, clips, options)).c_str());
  return 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
articulatory::LandmarkColumns ParseLandmarkColumns(const std::string& name) {
  if (name == "observed") return articulatory::LandmarkColumns::kObserved;
  if (name == "model") return articulatory::LandmarkColumns::kModel;
  if (name == "both") return articulatory::LandmarkColumns::kBoth;
  if (name == "none") return articulatory::LandmarkColumns::kNone;
  throw std::invalid_argument("--landmarks must be observed, model, both or none, not " + name);
}

std::optional<articulatory::ImageSize> ParseImageSize(const std::string& text) {
  if (text.empty()) return std::nullopt;
  int width = 0, height = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &rest) != 3 || x != 'x' ||
      width <= 0 || height <= 0)
    throw std::invalid_argument("--image-size must be WIDTHxHEIGHT, e.g. 720x576, not " + text);
  return articulatory::ImageSize{width, height};
}

namespace {

// A landmark table's pose without the video's frame size, said in one line; nothing when the
// camera is known.
void WarnOfTheCamera(const pipeline::ParamsTrack& params) {
  const std::string& input = params.input.name;
  if (params.camera.origin != articulatory::CameraOrigin::kTrackMean) {
    if (!params.input.notice.empty())
      std::fprintf(stderr, "avpuppet: notice: %s\n", params.input.notice.c_str());
    return;
  }
  const std::string why =
      !params.input.notice.empty() ? params.input.notice
      : articulatory::ClassifyInput(input) == articulatory::InputKind::kLandmarkCsv
          ? "no sidecar " + io::SidecarPath(input).string() + " beside it"
          : "a folder of .pts files";
  std::fprintf(stderr,
               "avpuppet: warning: the frame size of %s's video is unknown (%s): pose_T* and "
               "pose_R* take the principal point at the track's mean head position, not the "
               "image centre; give --image-size WIDTHxHEIGHT\n",
               input.c_str(), why.c_str());
}

}  // namespace

int RunParams(const ParamsFlags& f) {
  const articulatory::LandmarkColumns columns = ParseLandmarkColumns(f.landmarks);
  pipeline::ParamsOptions options;
  options.image_size = ParseImageSize(f.image_size);
  options.fit = FitFlags(f.bound, f.prior);
  options.resample_fps = f.fps;
  const ModelChoice choice = f.model.Load();
  const ArticulatoryModel* model = choice.speaker_model();
  std::optional<appearance::AppearanceModel> looks;
  if (!f.appearance.empty()) looks = appearance::LoadAppearanceModel(f.appearance);
  options.model = model;
  options.prior = choice.calibration();
  options.appearance = looks ? &*looks : nullptr;
  const bool video = articulatory::ClassifyInput(f.input) == articulatory::InputKind::kVideo;
  if (looks && !video)
    throw std::invalid_argument("--appearance reads the pixels: give the video, not " + f.input);
  CreateParent(f.output);
  // Created now, so an unwritable output fails before any work; it appears only on Commit().
  avatar::FaceMapping face_mapping;
  if (!f.mapping.empty()) face_mapping = avatar::LoadFaceMapping(f.mapping);
  if (looks) face_mapping.eyelids = avatar::EyelidSource::kRecord;  // the map measured them
  articulatory::ParamsCsvWriter writer(f.output, columns, f.face_state);
  f.arkit.CheckWritable();
  // The face state for the table's columns, the ARKit files or both; the files open once the
  // frame rate is known and appear after the table.
  const bool face_states = f.face_state || f.arkit.any();
  std::optional<FaceStateFiles> files;
  if (!f.quiet)
    std::fprintf(stderr, "params: %s\n",
                 articulatory::AppearanceSources(looks ? &*looks : nullptr).c_str());

  long long frames = 0, found = 0;
  std::string appearance_notice;
  articulatory::ParamsMetadata metadata;
  if (model && video) {
    // Streaming: each frame is tracked, fitted and written; nothing accumulates.
    auto tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
    pipeline::ParamsStream stream(f.input, options, *tracker);
    const int total = stream.Info().frame_count.value_or(-1);
    Progress progress("params " + f.input, f.quiet);
    const Interrupt interrupt;
    avatar::FaceStateStream faces(face_mapping, {}, avatar::LipAperture::FromModel(*model));
    files.emplace(f.arkit, stream.Info().output_fps);
    const pipeline::StreamSummary summary =
        stream.Run([&](const Frame& frame, const articulatory::ParamsRecord& record) {
          const FaceState state = face_states ? faces.Next(record) : FaceState{};
          writer.Write(record, &state);
          files->Write(record, state);
          progress.Update(frame.index + 1, total);
          return !interrupt.interrupted();
        });
    progress.Finish();
    if (interrupt.interrupted()) throw std::runtime_error("interrupted; nothing written");
    frames = summary.frames;
    found = summary.faces;
    appearance_notice = summary.appearance_notice;
    metadata = stream.Metadata(summary);
  } else {
    std::unique_ptr<tracking::FaceTracker> tracker;
    if (video) {
      tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
      if (!f.quiet) std::fprintf(stderr, "tracking %s\n", f.input.c_str());
    }
    Progress tracking_progress("tracking", f.quiet);
    const pipeline::ParamsTrack params = pipeline::ParamsForInput(
        f.input, options, tracker.get(),
        video ? tracking_progress.Frames(FrameCountOf(f.input, f.fps)) : tracking::FrameCallback{});
    tracking_progress.Finish();
    WarnOfTheCamera(params);
    if (params.calibrated) {
      if (!f.quiet)
        std::fprintf(stderr, "calibrated on %s:\n%s", f.input.c_str(),
                     articulatory::FormatVarianceReport(params.model).c_str());
      if (!f.save_model.empty()) articulatory::SaveModel(f.save_model, params.model);
    }
    std::vector<FaceState> states;
    if (face_states)
      states = avatar::FaceStatesForTrack(params.track, face_mapping, {},
                                          avatar::LipAperture::FromModel(params.model));
    metadata = pipeline::ParamsMetadataOf(params);
    files.emplace(f.arkit, metadata.fps > 0 ? metadata.fps : puppet::TrackFps(params.track));
    for (std::size_t i = 0; i < params.track.size(); ++i) {
      writer.Write(params.track[i], f.face_state ? &states[i] : nullptr);
      if (face_states) files->Write(params.track[i], states[i]);
    }
    frames = static_cast<long long>(params.track.size());
    found = params.faces;
    appearance_notice = params.appearance_notice;
  }
  if (found == 0) throw std::runtime_error("no face in any frame of " + f.input);
  writer.Commit(metadata);
  files->Commit();
  if (!appearance_notice.empty())
    std::fprintf(stderr, "avpuppet: notice: appearance: %s\n", appearance_notice.c_str());
  if (!f.quiet)
    std::fprintf(stderr, "%s: %lld frames, %lld with parameters; wrote %s\n", f.input.c_str(),
                 frames, found, f.output.c_str());
  return 0;
}

Command RegisterTrainModel(CLI::App& app) {
  auto flags = std::make_shared<TrainModelFlags>();
  CLI::App* c = app.add_subcommand(
      "train-model", "Learn a speaker's articulatory model (jaw1, lips1-3, eyebrow) by guided PCA");
  c->add_option("inputs", flags->inputs,
                "Landmark CSVs from 'avpuppet track', folders of .pts files, or videos (tracked "
                "here)")
      ->required();
  c->add_option("-o,--output", flags->output, "Model file to write (JSON)")->required();
  c->add_option("--speaker", flags->speaker, "Name stored in the model, e.g. 'GRID s1'");
  c->add_option("--outlier-z", flags->outlier_z,
                "Drop frames whose RMS robust z-score exceeds this (tracking failures); 0 keeps "
                "all")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--generic-prior", flags->prior,
                "Generic prior from 'avpuppet train-prior' to adapt from below " +
                    std::to_string(articulatory::kAdaptBelowFrames) +
                    " frames; without it, the built-in one");
  c->add_flag("--no-prior", flags->no_prior, "Train on the inputs alone, however short");
  c->add_option("--fps", flags->fps, "Resample videos to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", flags->quiet, "No progress on stderr");
  flags->tracking.Add(*c);
  return [flags] { return RunTrainModel(*flags); };
}

Command RegisterTrainPrior(CLI::App& app) {
  auto flags = std::make_shared<TrainPriorFlags>();
  CLI::App* c = app.add_subcommand(
      "train-prior",
      "Learn the generic articulatory prior that short clips adapt from, from many talkers");
  c->add_option("talkers", flags->talkers,
                "One per talker: a folder of their videos, or one video, landmark CSV or folder "
                "of .pts files")
      ->required();
  c->add_option("-o,--output", flags->output, "Prior file to write (JSON)")->required();
  c->add_option("--strength", flags->strength,
                "What the prior counts as, in frames of the speaker's own speech")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--fps", flags->fps, "Resample videos to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", flags->quiet, "No progress on stderr");
  flags->tracking.Add(*c);
  return [flags] { return RunTrainPrior(*flags); };
}

Command RegisterParams(CLI::App& app) {
  auto flags = std::make_shared<ParamsFlags>();
  CLI::App* c = app.add_subcommand(
      "params", "Per-frame head pose and articulatory parameters from a video or landmark CSV");
  c->add_option("input", flags->input, "A video, or a landmark CSV from 'avpuppet track'")
      ->required();
  c->add_option("-o,--output", flags->output, "Parameter CSV to write")->required();
  flags->model.Add(*c, "the model is calibrated on the input itself");
  c->add_option("--save-model", flags->save_model,
                "Without --model: also write the model calibrated on the input");
  c->add_option("--appearance", flags->appearance,
                "Appearance model from 'avpuppet train-appearance': eyelids and tongue from the "
                "pixels (without it: eyelids from the lid landmarks, the tongue follows the jaw)");
  c->add_option("--landmarks", flags->landmarks,
                "Landmark columns: observed (tracked points), model (denoised reconstruction), "
                "both, none")
      ->capture_default_str();
  c->add_option("--bound", flags->bound, "Keep each parameter within +-N SD; 0: unbounded")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--prior", flags->prior,
                "Weight of a N(0,1) prior on the parameters (ridge); 0: plain least squares")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--image-size", flags->image_size,
                "WIDTHxHEIGHT of the video a landmark CSV came from, for the camera of the pose "
                "(wins over the CSV's sidecar; without either, a warning)");
  c->add_option("--fps", flags->fps, "Resample a video to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("--face-state", flags->face_state,
              "Add the face state the avatars are driven with after the other columns: the 52 "
              "ARKit blendshapes by name (jawOpen, mouthClose, ..., 0..1; the speaker's closed "
              "rest gives mouthClose = jawOpen) and gaze_l_yaw, gaze_l_pitch, gaze_r_yaw, "
              "gaze_r_pitch (radians)");
  c->add_option("--mapping", flags->mapping,
                "Avatar mapping JSON whose face_state section maps the parameters to the face "
                "state (with --face-state)");
  flags->arkit.Add(*c);
  c->add_flag("-q,--quiet", flags->quiet, "No progress or summary on stderr");
  flags->tracking.Add(*c);
  c->footer(
      "\nThe CSV's columns, one row per frame, [unit] (--landmarks observed, the default):\n" +
      io::DescribeColumns(
          articulatory::ParamsCsvColumns(articulatory::LandmarkColumns::kObserved)) +
      "--landmarks both adds mx_0..mx_67, my_0..my_67 [px] (the model's reconstruction); "
      "--face-state adds the 52\nARKit blendshapes [0..1] (browDownLeft..tongueOut) and "
      "gaze_l_yaw, gaze_l_pitch, gaze_r_yaw, gaze_r_pitch [rad].\n"
      "Beside it, its sidecar OUTPUT.json (p.csv -> p.csv.json): the input, its frame size, the "
      "camera the pose\nis in and every column's unit. A landmark CSV's frame size and camera "
      "come from its own sidecar\n(INPUT.json, written by 'track'). docs/formats.md describes "
      "the files.");
  return [flags] { return RunParams(*flags); };
}

Command RegisterEvalClosures(CLI::App& app) {
  auto flags = std::make_shared<ClosureFlags>();
  CLI::App* c = app.add_subcommand(
      "eval-closures",
      "On GRID clips with .align files: do the lips close on bilabial words, and only there?");
  c->add_option("dir", flags->dir, "Folder of GRID clips (ID.mpg + ID.align)")->required();
  c->add_option("--tracks", flags->tracks,
                "Folder of landmark CSVs (ID.csv from 'avpuppet track') to use instead of "
                "tracking the videos");
  flags->model.Add(*c, "calibrated on the clips themselves");
  c->add_option("--range-fraction", flags->range_fraction,
                "Closure threshold: the speaker's closed level plus this fraction of the range")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("-q,--quiet", flags->quiet, "No progress on stderr");
  flags->tracking.Add(*c);
  return [flags] { return RunEvalClosures(*flags); };
}

}  // namespace avp::cli
