// avpuppet select-frames | train-appearance: the per-speaker appearance workflow - pick the
// frames to annotate, then learn the linear maps from eye and mouth DCT coefficients to eyelid
// closure and the tongue (annotation itself: annotate_command.cpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/appearance/select_job.h"
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"

namespace avp::cli {
namespace {

struct SelectFlags {
  std::vector<std::string> inputs;
  std::string output;
  double eye_fraction = 0.017;
  double mouth_fraction = 0.028;
  int eye_block = 15;
  int mouth_block = 13;
  double fps = 0.0;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunSelectFrames(const SelectFlags& f) {
  appearance::SelectJobOptions options;
  options.eye_fraction = f.eye_fraction;
  options.mouth_fraction = f.mouth_fraction;
  options.features.eye.block = f.eye_block;
  options.features.mouth.block = f.mouth_block;
  options.resample_fps = f.fps;
  for (const auto* r : {&options.features.eye, &options.features.mouth})
    if (r->block > r->patch_height)
      throw std::invalid_argument("a DCT block of " + std::to_string(r->block) +
                                  " does not fit the " + std::to_string(r->patch_width) + "x" +
                                  std::to_string(r->patch_height) + " patch");
  PassLines lines("select-frames", f.quiet);
  options.log = lines.Log();
  options.progress = lines.Passes();
  // The folder's parent: the folder itself appears only when the selection is complete.
  const std::filesystem::path output(f.output);
  CreateParent(output.has_filename() ? output : output.parent_path());
  auto tracker = tracking::CreateFaceTracker(f.tracking.ToOptions());
  const appearance::SelectJobResult r =
      appearance::SelectFramesForAnnotation(f.inputs, *tracker, f.output, options);
  lines.Finish();
  int counts[appearance::kRegionCount] = {};
  for (const auto& item : r.selection.items) ++counts[static_cast<int>(item.region)];
  std::printf(
      "%d frames, %d with a face; selected %d left-eye, %d right-eye and %d mouth crops "
      "(%.1f%%, %.1f%%, %.1f%%)\n",
      r.frames, r.frames_with_face, counts[0], counts[1], counts[2],
      100.0 * counts[0] / r.frames_with_face, 100.0 * counts[1] / r.frames_with_face,
      100.0 * counts[2] / r.frames_with_face);
  for (int k = 0; k < appearance::kRegionCount; ++k)
    if (r.region_failures[std::size_t(k)] > 0)
      std::printf("  %d frames without a usable %s crop (leaving the image or too small)\n",
                  r.region_failures[std::size_t(k)],
                  std::string(appearance::RegionName(appearance::Region(k))).c_str());
  std::printf(
      "wrote %s: eyelid labels pre-filled from the landmarks, tongue labels to set with "
      "'avpuppet annotate %s'\n",
      f.output.c_str(), f.output.c_str());
  return 0;
}

struct TrainAppearanceFlags {
  std::string selection;
  std::string output;
  std::string speaker;
  int min_labels = 10;
  int folds = 5;
};

int RunTrainAppearance(const TrainAppearanceFlags& f) {
  const appearance::Selection selection = appearance::ReadSelection(f.selection);
  const appearance::Annotations annotations = appearance::ReadAnnotations(f.selection, selection);
  appearance::AppearanceTrainingOptions options;
  options.min_labels = f.min_labels;
  options.cv.folds = f.folds;
  CheckWritable(f.output);
  appearance::AppearanceModel model = appearance::TrainAppearance(selection, annotations, options);
  model.speaker =
      f.speaker.empty() ? std::filesystem::path(f.selection).filename().string() : f.speaker;
  int by_person = 0, not_visible = 0;
  for (const auto& [id, label] : annotations.labels) {
    by_person += label.source == "person";
    not_visible += label.not_visible;
  }
  std::printf("%zu of %zu items labelled (%d by a person; %d marked not visible, left out)\n%s",
              annotations.labels.size(), selection.items.size(), by_person, not_visible,
              appearance::FormatAppearanceReport(model).c_str());
  appearance::SaveAppearanceModel(f.output, model);
  std::printf("wrote %s\n", f.output.c_str());
  return 0;
}

}  // namespace

Command RegisterSelectFrames(CLI::App& app) {
  auto f = std::make_shared<SelectFlags>();
  CLI::App* c = app.add_subcommand(
      "select-frames",
      "Pick a speaker's most different eye and mouth frames (vector quantisation) for annotation");
  c->add_option("inputs", f->inputs, "Videos of the speaker")->required();
  c->add_option("-o,--output", f->output, "Selection folder to create (must be new or empty)")
      ->required();
  c->add_option("--eye-fraction", f->eye_fraction, "Share of frames selected per eye")
      ->capture_default_str()
      ->check(CLI::Range(0.0001, 1.0));
  c->add_option("--mouth-fraction", f->mouth_fraction, "Share of frames selected for the mouth")
      ->capture_default_str()
      ->check(CLI::Range(0.0001, 1.0));
  c->add_option("--eye-block", f->eye_block, "Keep NxN eye DCT coefficients (minus DC)")
      ->capture_default_str()
      ->check(CLI::Range(2, 20));
  c->add_option("--mouth-block", f->mouth_block, "Keep NxN mouth DCT coefficients (minus DC)")
      ->capture_default_str()
      ->check(CLI::Range(2, 28));
  c->add_option("--fps", f->fps, "Resample the videos to this frame rate; 0 keeps the source's")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunSelectFrames(*f); };
}

Command RegisterTrainAppearance(CLI::App& app) {
  auto f = std::make_shared<TrainAppearanceFlags>();
  CLI::App* c = app.add_subcommand(
      "train-appearance",
      "Learn the maps from eye and mouth DCT coefficients to eyelids and tongue from an annotated "
      "selection");
  c->add_option("selection", f->selection, "Selection folder from 'avpuppet select-frames'")
      ->required();
  c->add_option("-o,--output", f->output, "Appearance model to write (JSON)")->required();
  c->add_option("--speaker", f->speaker, "Name stored in the model");
  c->add_option("--min-labels", f->min_labels, "Labelled items a map needs")
      ->capture_default_str()
      ->check(CLI::Range(3, 100000));
  c->add_option("--folds", f->folds, "Cross-validation folds")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  return [f] { return RunTrainAppearance(*f); };
}

}  // namespace avp::cli
