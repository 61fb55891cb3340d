// avpuppet: one binary, one subcommand per stage.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/output_guard.h"
#include "avpuppet/core/temporaries.h"
#include "avpuppet/render/renderer.h"

int main(int argc, char** argv) {
  avp::render::KeepFreedMemoryInTheHeap();  // process-wide, so here and not in the library
  avp::RemoveTemporariesOnSignal();         // a signal that ends a command leaves nothing
  CLI::App app{
      "avpuppet: measure the speech movements of a face in video and drive an avatar with "
      "them"};
  app.require_subcommand(0, 1);  // none: the help below, exit 0
  app.set_version_flag("--version", "avpuppet 0.1.0");
  std::vector<std::pair<CLI::App*, avp::cli::Command>> commands;
  const auto add = [&](auto register_fn) {
    const std::size_t before = app.get_subcommands({}).size();
    avp::cli::Command run = register_fn(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  };
  // In the order of the help's groups below.
  add(avp::cli::RegisterPuppet);
  add(avp::cli::RegisterLive);
  add(avp::cli::RegisterRender);
  add(avp::cli::RegisterTrack);
  add(avp::cli::RegisterParams);
  add(avp::cli::RegisterBatch);
  add(avp::cli::RegisterTrainModel);
  add(avp::cli::RegisterTrainPrior);
  add(avp::cli::RegisterSelectFrames);
  add(avp::cli::RegisterAnnotate);
  add(avp::cli::RegisterTrainAppearance);
  add(avp::cli::RegisterSelectLandmarkFrames);
  add(avp::cli::RegisterTrainTracker);
  add(avp::cli::RegisterTrainAsm);
  add(avp::cli::RegisterStimuli);
  add(avp::cli::RegisterExperiment);
  add(avp::cli::RegisterAnalyze);
  add(avp::cli::RegisterEvalTransfer);
  add(avp::cli::RegisterEvalClosures);
  add(avp::cli::RegisterEvalTracker);
  add(avp::cli::RegisterEvalLandmarks);
  add(avp::cli::RegisterBench);
  add(avp::cli::RegisterCalibrateDetector);

  // The help lists the commands by what they are for, the job first and developers' tools last.
  const std::pair<const char*, std::vector<const char*>> groups[] = {
      {"The job: a speaker's video to the avatar", {"puppet", "render"}},
      {"Its steps", {"track", "params"}},
      {"Corpora", {"batch"}},
      {"Training (a speaker's models, the trackers, the appearance maps)",
       {"train-model", "train-prior", "select-frames", "annotate", "train-appearance",
        "select-landmark-frames", "train-tracker", "train-asm"}},
      {"Perception experiments", {"stimuli", "experiment", "analyze"}},
      {"Evaluation", {"eval-transfer", "eval-closures", "eval-tracker", "eval-landmarks"}},
      {"Developers' tools", {"bench", "calibrate-detector"}},
  };
  for (const auto& [group, names] : groups)
    for (const char* name : names) app.get_subcommand(name)->group(group);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (app.get_subcommands().empty()) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }
  try {
    for (auto& [sub, run] : commands) {
      if (!sub->parsed()) continue;
      if (const std::string error = avp::cli::OutputOverInput(*sub); !error.empty()) {
        std::fprintf(stderr, "avpuppet: error: %s\n", error.c_str());
        return 1;
      }
      return run();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avpuppet: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
