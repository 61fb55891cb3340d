// avpuppet live: a webcam, or a video played as one, -> face state -> VMC / OSC / CSV, the
// avatar in a window, a recording.
#include <cstdio>
#include <memory>
#include <string>

#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/cli/avatar_flags.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/live/live_job.h"

namespace avp::cli {
namespace {

struct LiveFlags {
  std::string input;
  int camera = -1;
  bool realtime = false;
  std::string model;
  std::string save_model;
  std::string mapping;
  std::string vmc;
  std::string osc;
  std::string csv;
  bool window = false;
  bool side_by_side = false;
  bool show_landmarks = false;
  std::string record;
  std::string avatar;
  bool plain_face = false;
  std::string size = "640x480";
  std::string view = "front";
  std::string backend = "auto";
  bool quiet = false;
  TrackingFlags tracking;
};

int RunLive(const LiveFlags& f) {
  live::LiveOptions options;
  if ((f.camera >= 0) == !f.input.empty())
    throw std::invalid_argument("live: give one input, --camera N or --input FILE");
  if (f.camera >= 0) {
    options.camera = f.camera;
    if (f.realtime) throw std::invalid_argument("--realtime is for a file: a camera is live");
  } else {
    options.input = f.input;
  }
  options.realtime = f.realtime;
  if (!f.vmc.empty()) options.vmc = live::ParseEndpoint(f.vmc, "--vmc");
  if (!f.osc.empty()) options.osc = live::ParseEndpoint(f.osc, "--osc", live::kDefaultOscPort);
  if (f.vmc.empty() && f.osc.empty() && f.csv.empty() && !f.window && f.record.empty())
    throw std::invalid_argument(
        "live: nothing to output; give --window, --vmc HOST:PORT, --osc HOST:PORT, --csv FILE "
        "or --record FILE.mp4");
  if (f.side_by_side && !f.window && f.record.empty())
    throw std::invalid_argument("--side-by-side is for --window or --record");
  if (!f.csv.empty()) CheckWritable(f.csv);
  if (!f.record.empty()) {
    CheckVideoOutput(f.record);
    CheckWritable(f.record);
  }
  if (!f.save_model.empty()) {
    if (!f.model.empty())
      throw std::invalid_argument(
          "--save-model saves the model learnt as frames arrive: not with --model");
    CheckWritable(f.save_model);
  }
  options.csv = f.csv;
  options.save_model = f.save_model;
  std::optional<articulatory::ArticulatoryModel> model;
  if (!f.model.empty()) {
    model = articulatory::LoadModel(f.model);
    options.model = &*model;
  }
  if (!f.mapping.empty()) options.mapping = avatar::LoadFaceMapping(f.mapping);
  options.view.window = f.window;
  options.view.side_by_side = f.side_by_side;
  if (f.show_landmarks && !f.side_by_side)
    throw std::invalid_argument("--show-landmarks draws on the speaker: give --side-by-side");
  options.view.show_landmarks = f.show_landmarks;
  options.view.record = f.record;
  options.view.backend = f.backend;
  options.view.scene.view = puppet::ParseView(f.view);
  std::tie(options.view.width, options.view.height) = ParseFrameSize(f.size);
  if (f.window || !f.record.empty()) options.view.avatar = ChooseAvatar(f.avatar, f.plain_face);
  auto tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
  const Interrupt interrupt;
  options.cancelled = [&interrupt] { return interrupt.interrupted(); };
  options.started = [&](const std::string& window_error) {
    if (!window_error.empty())
      std::fprintf(stderr, "avpuppet: live: %s; the other outputs go on\n", window_error.c_str());
    if (!f.quiet && !options.view.avatar.notice.empty())
      std::fprintf(stderr, "avpuppet: notice: %s\n", options.view.avatar.notice.c_str());
    if (!f.quiet && f.window && window_error.empty())
      std::fprintf(stderr,
                   "live: the avatar is in the window; Esc or q there (or Ctrl-C here) "
                   "stops\n");
  };
  const live::LiveResult r = live::RunLive(options, *tracker);
  if (!r.vmc_report.empty()) std::fprintf(stderr, "%s\n", r.vmc_report.c_str());
  if (!r.osc_report.empty()) std::fprintf(stderr, "%s\n", r.osc_report.c_str());
  if (!f.quiet) {
    const std::string name = options.camera ? "camera " + std::to_string(f.camera) : f.input;
    char latency[160] = "not --realtime";
    if (!r.times.empty()) {
      int n = std::snprintf(latency, sizeof latency, "median latency %.1f ms to the outputs",
                            r.median_latency_ms);
      if (!r.shown_ms.empty())
        std::snprintf(latency + n, sizeof latency - static_cast<std::size_t>(n),
                      ", %.1f ms to the window", Median(r.shown_ms));
    }
    std::fprintf(stderr,
                 "live %s: %lld frames (%lld with a face), %lld dropped to keep up with %.2f fps; "
                 "%s; %.1f s%s\n",
                 name.c_str(), r.frames, r.faces, r.dropped, r.fps, latency, r.seconds,
                 r.stopped ? "; stopped" : "");
    if (!options.model)
      std::fprintf(stderr,
                   "live: the speaker's model learnt as frames arrived (%d calibrations)%s\n",
                   r.calibrations, r.model_saved ? ("; saved to " + f.save_model).c_str() : "");
    if (r.recorded) std::fprintf(stderr, "live: recorded %s\n", f.record.c_str());
  }
  return 0;
}

}  // namespace

Command RegisterLive(CLI::App& app) {
  auto f = std::make_shared<LiveFlags>();
  CLI::App* c = app.add_subcommand(
      "live",
      "Frame by frame from a webcam (or a video played as one) to the avatar: a window, VMC "
      "over UDP (VSeeFace and other avatar programs), plain OSC, a Live Link Face CSV, a "
      "recording");
  c->add_option("--input", f->input,
                "A video file, played as a camera delivers it "
                "with --realtime");
  c->add_option("--camera", f->camera, "A webcam: N for /dev/videoN")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("--realtime", f->realtime,
              "Play the file at its own frame rate, as a camera would deliver it, dropping "
              "frames rather than falling behind");
  c->add_option("--model", f->model,
                "The speaker's model, from 'avpuppet train-model' or 'params --save-model'; "
                "without it the model is learnt from the generic prior as frames arrive");
  c->add_option("--save-model", f->save_model,
                "Without --model: write the model learnt from this session at the end (use it "
                "next time with --model)");
  c->add_option("--mapping", f->mapping,
                "Avatar mapping JSON whose face_state section maps the parameters to the face "
                "state");
  c->add_flag("--window", f->window, "Show the avatar in a window (Esc or q closes it and stops)");
  c->add_flag("--side-by-side", f->side_by_side,
              "The speaker beside the avatar, in the window and the recording");
  c->add_flag("--show-landmarks", f->show_landmarks,
              "With --side-by-side: the tracked landmarks drawn on the speaker");
  c->add_option("--record", f->record,
                "Record what the window shows (the avatar, at the input's frame rate, with a "
                "file input's sound) to an MP4");
  AddAvatarChoice(*c, &f->avatar, &f->plain_face);
  c->add_option("--size", f->size, "The avatar's picture, WIDTHxHEIGHT (default 640x480)");
  c->add_option("--view", f->view, "front, side, or xray (side, translucent skin, the tongue)");
  c->add_option("--backend", f->backend, "Renderer backend: auto, egl or osmesa");
  c->add_option("--vmc", f->vmc,
                "Send the face state as VMC protocol bundles over UDP to HOST:PORT (port 39539 "
                "unless given): VSeeFace, VMagicMirror, Warudo");
  c->add_option("--osc", f->osc,
                "Send every value of the face state as plain OSC (/avp/blend, /avp/head, "
                "/avp/gaze, /avp/tongue, /avp/time) over UDP to HOST:PORT (port 9000 unless "
                "given)");
  c->add_option("--csv", f->csv, "Write the face state as a Live Link Face CSV");
  c->add_flag("-q,--quiet", f->quiet, "No summary on stderr");
  f->tracking.Add(*c);
  return [f] { return RunLive(*f); };
}

}  // namespace avp::cli
