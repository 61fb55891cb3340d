// avpuppet render | puppet: parameters -> the avatar video with the speaker's sound; and the
// whole job from a video in one command.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/puppet/render_job.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

// The options `render` and `puppet` share: the look of the avatar video and the manipulations.
struct AvatarFlags {
  std::string view = "front";
  std::string size = "720x576";
  std::string background;
  std::string avatar;
  std::string mapping;
  std::vector<std::string> gains, delays, scales, freezes;
  std::string backend = "auto";
  bool side_by_side = false;
  bool frame_like_speaker = false;
  double fps = 0.0;
  bool quiet = false;
  CLI::Option* size_option = nullptr;

  void Add(CLI::App& c) {
    c.add_option("--view", view, "front, side, or xray (side view, translucent skin: the tongue)")
        ->capture_default_str();
    size_option =
        c.add_option("--size", size, "Avatar image size WIDTHxHEIGHT")->capture_default_str();
    c.add_flag("--frame-like-speaker", frame_like_speaker,
               "Frame the avatar like the speaker's video: its size, the eyes where the "
               "speaker's are on average (front view; not with --size)");
    c.add_option("--background", background, "Background colour R,G,B in 0..255");
    c.add_option("--avatar", avatar,
                 "builtin, ict, or a glTF / GLB / VRM file (default: the ICT face of the data "
                 "folder, else the built-in head)");
    c.add_option("--mapping", mapping,
                 "Mapping JSON whose face_state section maps the parameters to the face state "
                 "(see README)");
    c.add_option("--gain", gains, "Override a face-state gain, e.g. --gain jaw_open=0.15");
    c.add_option("--delay", delays, "Delay a parameter, e.g. --delay jaw1=80ms");
    c.add_option("--scale", scales, "Scale a parameter about its mean, e.g. --scale lips2=0.5");
    c.add_option("--freeze", freezes,
                 "Hold a parameter at the speaker's mean, e.g. --freeze lips1");
    c.add_option("--backend", backend, "Renderer: auto (EGL, then OSMesa), egl, osmesa")
        ->capture_default_str();
    c.add_flag("-q,--quiet", quiet, "No progress or summary on stderr");
  }

  puppet::RenderJobOptions ToOptions() const {
    puppet::RenderJobOptions o;
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 ||
        h < 16 || w > 8192 || h > 8192 || w % 2 || h % 2)
      throw std::invalid_argument(
          "--size must be WIDTHxHEIGHT with even sides, e.g. 720x576, not " + size);
    o.width = w;
    o.height = h;
    o.scene.view = puppet::ParseView(view);
    if (!background.empty()) {
      int r = 0, g = 0, b = 0;
      if (std::sscanf(background.c_str(), "%d,%d,%d%c", &r, &g, &b, &rest) != 3 || r < 0 || g < 0 ||
          b < 0 || r > 255 || g > 255 || b > 255)
        throw std::invalid_argument("--background must be R,G,B in 0..255, not " + background);
      o.scene.background = {render::LinearFromSrgb(r / 255.0f), render::LinearFromSrgb(g / 255.0f),
                            render::LinearFromSrgb(b / 255.0f)};
    }
    if (!mapping.empty()) o.mapping = avatar::LoadFaceMapping(mapping);
    for (const std::string& g : gains) avatar::ApplyGainOverride(o.mapping, g);
    for (const std::string& d : delays) avatar::AddDelay(o.manipulations, d);
    for (const std::string& s : scales) avatar::AddScale(o.manipulations, s);
    for (const std::string& f : freezes) avatar::AddFreeze(o.manipulations, f);
    o.backend = backend;
    o.side_by_side = side_by_side;
    o.frame_like_speaker = frame_like_speaker;
    if (frame_like_speaker && o.scene.view != puppet::View::kFront)
      throw std::invalid_argument("--frame-like-speaker needs --view front");
    if (frame_like_speaker && size_option && size_option->count() > 0)
      throw std::invalid_argument(
          "--frame-like-speaker takes the speaker video's size: not with --size");
    o.fps = fps;
    // Last: loading an avatar takes a moment, the checks above none. Its notice is printed with
    // the job's (AvatarNotice), so that an error stays the only line.
    o.avatar = puppet::ChooseAvatar(avatar);
    return o;
  }
};

void AvatarNotice(const puppet::RenderJobOptions& options) {
  if (!options.avatar.notice.empty())
    std::fprintf(stderr, "avpuppet: notice: %s\n", options.avatar.notice.c_str());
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
  std::string model;
  std::string appearance;
  std::string params_out;
  AvatarFlags avatar;
  TrackingFlags tracking;
};

int RunPuppet(const PuppetFlags& f) {
  puppet::RenderJobOptions options = f.avatar.ToOptions();
  CheckWritable(f.output);
  if (!f.params_out.empty()) CheckWritable(f.params_out);
  if (articulatory::ClassifyInput(f.input) != articulatory::InputKind::kVideo)
    throw std::invalid_argument(f.input +
                                ": puppet takes a video (or image folder); for a "
                                "landmark or parameter table use params and render");
  std::optional<articulatory::ArticulatoryModel> model;
  if (!f.model.empty()) model = articulatory::LoadModel(f.model);
  std::optional<appearance::AppearanceModel> looks;
  if (!f.appearance.empty()) looks = appearance::LoadAppearanceModel(f.appearance);
  // The appearance model measures the eyelids; the model's own lip aperture calibrates a stream.
  if (looks) options.mapping.eyelids = avatar::EyelidSource::kRecord;
  if (model) options.aperture = avatar::LipAperture::FromModel(*model);
  pipeline::ParamsOptions params_options;
  params_options.resample_fps = f.avatar.fps;
  params_options.model = model ? &*model : nullptr;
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
  if (model && f.params_out.empty() && !options.frame_like_speaker) {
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
    const puppet::RenderJobResult r =
        puppet::RenderAvatarStream(produce, info.output_fps, f.output, options);
    progress.Finish();
    AvatarNotice(options);
    if (!r.audio_notice.empty())
      std::fprintf(stderr, "avpuppet: notice: %s\n", r.audio_notice.c_str());
    appearance_notice(notice);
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
  pipeline::ParamsTrack params = pipeline::ParamsForInput(f.input, params_options, tracker.get());
  if (params.calibrated && !f.avatar.quiet)
    std::fprintf(stderr, "calibrated on %s (%lld frames with a face)\n", f.input.c_str(),
                 params.faces);
  std::vector<articulatory::ParamsRecord> track = std::move(params.track);
  if (!f.params_out.empty()) {
    articulatory::ParamsCsvWriter writer(f.params_out, articulatory::LandmarkColumns::kObserved);
    for (const articulatory::ParamsRecord& r : track) writer.Write(r);
    writer.Commit();
  }
  appearance_notice(params.appearance_notice);
  return RunRenderJob(std::move(track), f.output, options, f.avatar.quiet, "puppet");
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
  c->add_option("--model", f->model,
                "Speaker model from 'avpuppet train-model'; without it, calibrated on the input");
  c->add_option("--appearance", f->appearance,
                "Appearance model from 'avpuppet train-appearance': eyelids and tongue from the "
                "pixels (without it: eyelids from the lid landmarks, the tongue follows the jaw)");
  c->add_option("--params-out", f->params_out, "Also write the per-frame parameters (CSV)");
  c->add_flag("--side-by-side", f->avatar.side_by_side, "Speaker | avatar in each frame");
  c->add_option("--fps", f->avatar.fps, "Resample the input to this frame rate; 0 keeps it")
      ->check(CLI::NonNegativeNumber);
  f->avatar.Add(*c);
  f->tracking.Add(*c);
  return [f] { return RunPuppet(*f); };
}

}  // namespace avp::cli
