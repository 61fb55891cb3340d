// avpuppet eval-transfer: does the avatar move as the speaker moved? The round trip speaker ->
// avatar render -> our tracker, compared frame by frame, and the lip-reading test on it.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/cli/avatar_flags.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/model_flags.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/transfer/transfer_eval.h"
#include "avpuppet/transfer/word_reading.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

struct TransferFlags {
  std::vector<std::string> clips;
  ModelFlags model;
  std::string align_dir;
  std::string output;
  std::string sheet;
  bool keep_renders = false;
  double closed_fraction = 0.25;
  int max_lag = 4;
  int neighbours = 1;
  AvatarFlags avatar;
  TrackingFlags tracking;
};

// The clip's alignment: DIR/NAME.align with --align, else NAME.align beside the clip if there is
// one (GRID's layout).
fs::path AlignmentOf(const fs::path& clip, const std::string& dir) {
  if (!dir.empty()) {
    const fs::path align = fs::path(dir) / (clip.stem().string() + ".align");
    if (!fs::exists(align))
      throw std::runtime_error(align.string() + ": no alignment for " + clip.string());
    return align;
  }
  fs::path beside = clip;
  beside.replace_extension(".align");
  return fs::exists(beside) ? beside : fs::path();
}

int RunEvalTransfer(const TransferFlags& f) {
  if (f.keep_renders && f.output.empty())
    throw std::invalid_argument("--keep-renders writes into the -o folder: give -o");
  transfer::TransferOptions options;
  options.closed_fraction = f.closed_fraction;
  options.max_lag = f.max_lag;
  options.tracking = f.tracking.ToOptions();
  std::vector<transfer::TransferClip> clips;
  for (const std::string& clip : f.clips) {
    if (!fs::is_regular_file(clip)) throw std::runtime_error(clip + ": no such video");
    clips.push_back({clip, AlignmentOf(clip, f.align_dir)});
  }
  if (!f.sheet.empty()) CheckWritable(f.sheet);
  std::optional<StagingFolder> out;
  if (!f.output.empty()) out.emplace(f.output, "choose a new folder for the results");
  if (f.keep_renders) {
    options.keep_renders = out->staging() / "renders";
    fs::create_directories(options.keep_renders);
  }
  const ModelChoice choice = f.model.Load();
  const articulatory::ArticulatoryModel* model = choice.speaker_model();
  options.params.model = model;
  options.params.prior = choice.calibration();
  options.sheet = f.sheet;
  // Last (it loads the avatar): the avatar, its mapping and the manipulations.
  options.render = f.avatar.ToOptions();
  if (model) options.render.aperture = avatar::LipAperture::FromModel(*model);
  if (const std::string why = options.Check(); !why.empty()) throw std::invalid_argument(why);

  Progress progress("eval-transfer", f.avatar.quiet, "clips");
  options.progress = [&](const std::string&, int done, int total) { progress.Update(done, total); };
  const Interrupt interrupt;
  options.cancelled = [&interrupt] { return interrupt.interrupted(); };
  const transfer::TransferReport report = transfer::EvaluateTransfer(clips, options);
  progress.Finish();
  transfer::WordReadingOptions reading_options;
  reading_options.neighbours = f.neighbours;
  const transfer::WordReading reading = transfer::ReadWords(report.clips, reading_options);

  std::string summary = transfer::FormatTransferReport(report);
  if (reading.words) summary += transfer::FormatWordReading(reading);
  if (out) {
    for (const transfer::ClipTransfer& c : report.clips)
      WriteFileAtomically(out->staging() / (c.name + ".csv"), transfer::ClipCsv(c));
    WriteFileAtomically(out->staging() / "summary.txt", summary);
    out->Commit();
  }
  std::fputs(summary.c_str(), stdout);
  AvatarNotice(options.render);
  if (!f.avatar.quiet) {
    if (out) std::fprintf(stderr, "wrote %s\n", f.output.c_str());
    if (!f.sheet.empty()) std::fprintf(stderr, "wrote %s\n", f.sheet.c_str());
  }
  return 0;
}

}  // namespace

Command RegisterEvalTransfer(CLI::App& app) {
  auto f = std::make_shared<TransferFlags>();
  CLI::App* c = app.add_subcommand(
      "eval-transfer",
      "Render the avatar from each clip, track the render and compare it with the speaker "
      "frame by frame: lips, jaw, lids, b/p/m closures, and a lip-reading test");
  c->add_option("clips", f->clips, "Videos of a speaking face (GRID: NAME.align beside them)")
      ->required();
  f->model.Add(*c, "each clip is calibrated on itself, as puppet does");
  c->add_option("--align", f->align_dir, "Folder of GRID .align files named as the clips");
  c->add_option("-o,--output", f->output,
                "A new folder for one CSV per clip (both faces' measures per frame) and "
                "summary.txt");
  c->add_option("--sheet", f->sheet,
                "Write a PNG contact sheet of speaker | avatar mouths at the speaker's b/p/m "
                "closures");
  c->add_flag("--keep-renders", f->keep_renders, "Keep the avatar videos in OUT/renders");
  c->add_option("--closed-fraction", f->closed_fraction,
                "Lips closed below this fraction of the face's own 95th-percentile opening")
      ->capture_default_str();
  c->add_option("--max-lag", f->max_lag, "Frames either side searched for the best r")
      ->capture_default_str();
  c->add_option("--neighbours", f->neighbours, "k of the lip-reading test's nearest neighbours")
      ->check(CLI::Range(1, 25))
      ->capture_default_str();
  f->avatar.AddDriving(*c);
  f->tracking.Add(*c);
  return [f] { return RunEvalTransfer(*f); };
}

}  // namespace avp::cli
