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
  app.require_subcommand(1);
  app.set_version_flag("--version", "avpuppet 0.1.0");
  std::vector<std::pair<CLI::App*, avp::cli::Command>> commands;
  const auto add = [&](auto register_fn) {
    const std::size_t before = app.get_subcommands({}).size();
    avp::cli::Command run = register_fn(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  };
  add(avp::cli::RegisterTrack);
  add(avp::cli::RegisterTrainModel);
  add(avp::cli::RegisterTrainPrior);
  add(avp::cli::RegisterParams);
  add(avp::cli::RegisterEvalClosures);
  add(avp::cli::RegisterEvalTransfer);
  add(avp::cli::RegisterRender);
  add(avp::cli::RegisterPuppet);
  add(avp::cli::RegisterSelectFrames);
  add(avp::cli::RegisterAnnotate);
  add(avp::cli::RegisterTrainAppearance);
  add(avp::cli::RegisterTrainAsm);
  add(avp::cli::RegisterSelectLandmarkFrames);
  add(avp::cli::RegisterTrainTracker);
  add(avp::cli::RegisterEvalTracker);
  add(avp::cli::RegisterEvalLandmarks);
  add(avp::cli::RegisterCalibrateDetector);
  add(avp::cli::RegisterBench);
  add(avp::cli::RegisterStimuli);
  add(avp::cli::RegisterExperiment);
  add(avp::cli::RegisterAnalyze);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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
