// avpuppet train-asm: the paper's tracker, an Active Shape Model trained on annotated images
// (landmarks/asm_model.h), usable everywhere with --tracker asm --tracker-model FILE.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/eval/landmark_eval.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/landmarks/asm_model.h"
#include "avpuppet/landmarks/ert_model.h"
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

}  // namespace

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
