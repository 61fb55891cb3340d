// avpuppet render | puppet: parameters -> the avatar video with the speaker's sound; and the
// whole job from a video in one command.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/cli/avatar_flags.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/face_state_files.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/model_flags.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/puppet/render_job.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

// After the job, so that an error stays the only line.
void EchoManipulations(const puppet::RenderJobOptions& options, bool quiet) {
  const std::string applied = DescribeManipulations(options.manipulations, options.audio_offset_s);
  if (!quiet && applied != "none") std::fprintf(stderr, "manipulations: %s\n", applied.c_str());
}

int RunRenderJob(std::vector<articulatory::ParamsRecord> track, const std::string& output,
                 puppet::RenderJobOptions options, bool quiet, const std::string& label) {
  Progress progress(label, quiet);
  options.progress = [&](int done, int total) { progress.Update(done, total); };
  const Interrupt interrupt;
  options.cancelled = [&interrupt] { return interrupt.interrupted(); };
  const puppet::RenderJobResult r = puppet::RenderAvatarVideo(track, output, options);
  progress.Finish();
  AvatarNotice(options);
  if (!r.audio_notice.empty())
    std::fprintf(stderr, "avpuppet: notice: %s\n", r.audio_notice.c_str());
  if (!quiet && !r.likeness.empty()) std::fprintf(stderr, "%s\n", r.likeness.c_str());
  EchoManipulations(options, quiet);
  if (!quiet)
    std::fprintf(stderr,
                 "wrote %s: %s, %d frames at %.2f fps%s; %.1f s (%.0f frames/s; render %.0f, "
                 "encode %.0f frames/s); %s\n",
                 output.c_str(), options.avatar.name.c_str(), r.frames, r.fps,
                 r.audio ? " with audio" : ", silent", r.seconds, r.frames / r.seconds,
                 r.frames / std::max(r.render_seconds, 1e-9),
                 r.frames / std::max(r.encode_seconds, 1e-9), r.backend.c_str());
  return 0;
}

struct RenderFlags {
  std::string params;
  std::string output;
  std::string audio;
  std::string source;
  AvatarFlags avatar;
};

int RunRender(const RenderFlags& f) {
  puppet::RenderJobOptions options = f.avatar.ToOptions();
  CheckVideoOutput(f.output);
  CheckWritable(f.output);
  std::vector<articulatory::ParamsRecord> track = articulatory::ReadParamsCsv(f.params);
  if (track.empty()) throw std::runtime_error(f.params + ": no frames");
  options.audio = f.audio;
  options.source = f.source.empty() ? f.audio : f.source;
  return RunRenderJob(std::move(track), f.output, options, f.avatar.quiet, "render");
}

struct PuppetFlags {
  std::string input;
  std::string output;
  ModelFlags model;
  std::string appearance;
  std::string params_out;
  FaceStateFileFlags arkit;
  AvatarFlags avatar;
  TrackingFlags tracking;
};

int RunPuppet(const PuppetFlags& f) {
  puppet::RenderJobOptions options = f.avatar.ToOptions();
  CheckVideoOutput(f.output);
  CheckWritable(f.output);
  if (!f.params_out.empty()) CheckWritable(f.params_out);
  f.arkit.CheckWritable();
  if (articulatory::ClassifyInput(f.input) != articulatory::InputKind::kVideo)
    throw std::invalid_argument(f.input +
                                ": puppet takes a video (or image folder); for a "
                                "landmark or parameter table use params and render");
  const ModelChoice choice = f.model.Load();
  const articulatory::ArticulatoryModel* model = choice.speaker_model();
  std::optional<appearance::AppearanceModel> looks;
  if (!f.appearance.empty()) looks = appearance::LoadAppearanceModel(f.appearance);
  // The appearance model measures the eyelids; the model's own lip aperture calibrates a stream.
  if (looks) options.mapping.eyelids = avatar::EyelidSource::kRecord;
  if (model) options.aperture = avatar::LipAperture::FromModel(*model);
  pipeline::ParamsOptions params_options;
  params_options.resample_fps = f.avatar.fps;
  params_options.model = model;
  params_options.prior = choice.calibration();
  params_options.appearance = looks ? &*looks : nullptr;
  const auto appearance_notice = [](const std::string& notice) {
    if (!notice.empty()) std::fprintf(stderr, "avpuppet: notice: appearance: %s\n", notice.c_str());
  };
  if (!f.avatar.quiet)
    std::fprintf(stderr, "puppet: %s\n",
                 articulatory::AppearanceSources(looks ? &*looks : nullptr).c_str());

  auto tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
  options.source = f.input;
  options.audio = f.input;
  if (model && f.params_out.empty() && !options.frame_like_speaker && !options.likeness &&
      !options.manipulations.NeedsWholeTrack()) {
    // With a model nothing needs the whole track first: decode, track + fit, render and encode
    // run at once, frame by frame.
    pipeline::ParamsStream stream(f.input, params_options, *tracker);
    const video::StreamInfo info = stream.Info();
    const bool side_by_side = options.side_by_side;
    std::string notice;
    const puppet::ParamsProducer produce = [&](const auto& emit) {
      notice = stream
                   .Run([&](const Frame& frame, const articulatory::ParamsRecord& record) {
                     puppet::StreamItem item;
                     item.record = record;
                     if (side_by_side) item.frame = frame.image;
                     return emit(std::move(item));
                   })
                   .appearance_notice;
    };
    Progress progress("puppet", f.avatar.quiet);
    options.progress = [&](int done, int) { progress.Update(done, info.frame_count.value_or(-1)); };
    const Interrupt interrupt;
    options.cancelled = [&interrupt] { return interrupt.interrupted(); };
    FaceStateFiles files(f.arkit, info.output_fps);
    if (f.arkit.any())
      options.face_state = [&files](const auto& r, const auto& s) { files.Write(r, s); };
    const puppet::RenderJobResult r =
        puppet::RenderAvatarStream(produce, info.output_fps, f.output, options);
    files.Commit();
    progress.Finish();
    AvatarNotice(options);
    if (!r.audio_notice.empty())
      std::fprintf(stderr, "avpuppet: notice: %s\n", r.audio_notice.c_str());
    appearance_notice(notice);
    EchoManipulations(options, f.avatar.quiet);
    if (!f.avatar.quiet)
      std::fprintf(stderr,
                   "wrote %s: %s, %d frames at %.2f fps%s, streamed; %.1f s (%.0f frames/s)\n",
                   f.output.c_str(), options.avatar.name.c_str(), r.frames, r.fps,
                   r.audio ? " with audio" : ", silent", r.seconds, r.frames / r.seconds);
    return 0;
  }

  // Track once (landmarks and the appearance readings, no frames kept), calibrate if needed,
  // fit every frame.
  if (!f.avatar.quiet) std::fprintf(stderr, "tracking %s\n", f.input.c_str());
  Progress tracking_progress("tracking", f.avatar.quiet);
  pipeline::ParamsTrack params =
      pipeline::ParamsForInput(f.input, params_options, tracker.get(),
                               tracking_progress.Frames(FrameCountOf(f.input, f.avatar.fps)));
  tracking_progress.Finish();
  if (params.calibrated && !f.avatar.quiet)
    std::fprintf(stderr, "calibrated on %s (%lld frames with a face%s%s)\n", f.input.c_str(),
                 params.faces,
                 params.model.provenance.adapted_from.empty() ? "" : ", adapted from ",
                 params.model.provenance.adapted_from.c_str());
  const articulatory::ParamsMetadata metadata = pipeline::ParamsMetadataOf(params);
  std::vector<articulatory::ParamsRecord> track = std::move(params.track);
  // The parameter table, what was measured beside what the avatar is driven with, is written
  // under its temporary name now and appears only with the video: a failed or interrupted
  // render leaves neither.
  std::optional<articulatory::ParamsCsvWriter> table;
  if (!f.params_out.empty()) {
    table.emplace(f.params_out, articulatory::LandmarkColumns::kObserved, false,
                  articulatory::DrivenColumns::kBesideMeasured);
    const std::vector<articulatory::ParamsRecord> driven =
        avatar::DrivenTrack(track, options.manipulations);
    for (std::size_t i = 0; i < track.size(); ++i) table->Write(track[i], nullptr, &driven[i]);
  }
  appearance_notice(params.appearance_notice);
  // The face states the render job poses the avatar with, written as it makes them.
  FaceStateFiles files(f.arkit, puppet::TrackFps(track));
  if (f.arkit.any())
    options.face_state = [&files](const auto& r, const auto& s) { files.Write(r, s); };
  const int status = RunRenderJob(std::move(track), f.output, options, f.avatar.quiet, "puppet");
  if (table) table->Commit(metadata);
  files.Commit();
  return status;
}

}  // namespace

Command RegisterRender(CLI::App& app) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* c = app.add_subcommand("render", "Render the avatar from a parameter CSV to an MP4");
  c->add_option("params", f->params, "Parameter CSV from 'avpuppet params'")->required();
  c->add_option("-o,--output", f->output, "MP4 to write (H.264, AAC audio)")->required();
  c->add_option("--audio", f->audio, "Take the sound from this file (usually the source video)");
  c->add_option("--source", f->source,
                "The speaker's video, for --side-by-side (default: the --audio file)");
  c->add_flag("--side-by-side", f->avatar.side_by_side, "Speaker | avatar in each frame");
  c->add_option("--fps", f->avatar.fps, "Output frame rate; 0: the table's")
      ->check(CLI::NonNegativeNumber);
  f->avatar.Add(*c);
  return [f] { return RunRender(*f); };
}

Command RegisterPuppet(CLI::App& app) {
  auto f = std::make_shared<PuppetFlags>();
  CLI::App* c = app.add_subcommand(
      "puppet", "The whole job: video in, an avatar speaking with the speaker's movements out");
  c->add_option("input", f->input, "A video of a speaking face")->required();
  c->add_option("-o,--output", f->output, "MP4 to write (H.264, with the input's audio)")
      ->required();
  f->model.Add(*c, "calibrated on the input");
  c->add_option("--appearance", f->appearance,
                "Appearance model from 'avpuppet train-appearance': eyelids and tongue from the "
                "pixels (without it: eyelids from the lid landmarks, the tongue follows the jaw)");
  c->add_option("--params-out", f->params_out,
                "Also write the per-frame parameters (CSV): the measured ones (measured_jaw1, ...) "
                "beside what the avatar was driven with after the manipulations (driven_jaw1, "
                "...)");
  f->arkit.Add(*c);
  c->add_flag("--side-by-side", f->avatar.side_by_side, "Speaker | avatar in each frame");
  c->add_option("--fps", f->avatar.fps, "Resample the input to this frame rate; 0 keeps it")
      ->check(CLI::NonNegativeNumber);
  f->avatar.Add(*c);
  f->tracking.Add(*c);
  return [f] { return RunPuppet(*f); };
}

}  // namespace avp::cli
