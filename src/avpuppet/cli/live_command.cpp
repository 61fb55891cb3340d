// avpuppet live: a video played as a camera would deliver it -> face state -> VMC / CSV.
#include <cstdio>
#include <memory>
#include <string>

#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/live/live_job.h"

namespace avp::cli {
namespace {

struct LiveFlags {
  std::string input;
  bool realtime = false;
  std::string model;
  std::string mapping;
  std::string vmc;
  std::string osc;
  std::string csv;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunLive(const LiveFlags& f) {
  live::LiveOptions options;
  options.input = f.input;
  options.realtime = f.realtime;
  if (!f.vmc.empty()) options.vmc = live::ParseEndpoint(f.vmc, "--vmc");
  if (!f.osc.empty()) options.osc = live::ParseEndpoint(f.osc, "--osc", live::kDefaultOscPort);
  if (f.vmc.empty() && f.osc.empty() && f.csv.empty())
    throw std::invalid_argument(
        "live: nothing to output; give --vmc HOST:PORT, --osc HOST:PORT or --csv FILE");
  if (!f.csv.empty()) CheckWritable(f.csv);
  options.csv = f.csv;
  const articulatory::ArticulatoryModel model = articulatory::LoadModel(f.model);
  options.model = &model;
  if (!f.mapping.empty()) options.mapping = avatar::LoadFaceMapping(f.mapping);
  auto tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
  const Interrupt interrupt;
  options.cancelled = [&interrupt] { return interrupt.interrupted(); };
  const live::LiveResult r = live::RunLive(options, *tracker);
  if (!r.vmc_report.empty()) std::fprintf(stderr, "%s\n", r.vmc_report.c_str());
  if (!r.osc_report.empty()) std::fprintf(stderr, "%s\n", r.osc_report.c_str());
  if (!f.quiet) {
    char latency[96] = "not --realtime";
    if (f.realtime)
      std::snprintf(latency, sizeof latency, "median latency %.1f ms", r.median_latency_ms);
    std::fprintf(stderr,
                 "live %s: %lld frames (%lld with a face), %lld dropped to keep up with %.2f fps; "
                 "%s; %.1f s%s\n",
                 f.input.c_str(), r.frames, r.faces, r.dropped, r.fps, latency, r.seconds,
                 r.stopped ? "; stopped" : "");
  }
  return 0;
}

}  // namespace

Command RegisterLive(CLI::App& app) {
  auto f = std::make_shared<LiveFlags>();
  CLI::App* c = app.add_subcommand(
      "live",
      "Frame by frame from a video to the avatar programs: VMC over UDP, a Live Link "
      "Face CSV");
  c->add_option("--input", f->input, "A video file (a camera is not supported yet)")->required();
  c->add_flag("--realtime", f->realtime,
              "Play the file at its own frame rate, as a camera would deliver it, dropping "
              "frames rather than falling behind");
  c->add_option("--model", f->model,
                "The speaker's model, from 'avpuppet train-model' or 'params --save-model'")
      ->required();
  c->add_option("--mapping", f->mapping,
                "Avatar mapping JSON whose face_state section maps the parameters to the face "
                "state");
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
