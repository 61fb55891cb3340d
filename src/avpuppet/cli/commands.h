// avpuppet's subcommands. Each Register* adds one subcommand to the app and returns the
// function that runs it once the command line is parsed; nothing below the CLI reads argv.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace avp::cli {

using Command = std::function<int()>;

Command RegisterTrack(CLI::App& app);
Command RegisterEvalLandmarks(CLI::App& app);
Command RegisterCalibrateDetector(CLI::App& app);
Command RegisterBench(CLI::App& app);
Command RegisterTrainModel(CLI::App& app);
Command RegisterTrainPrior(CLI::App& app);
Command RegisterParams(CLI::App& app);
Command RegisterEvalClosures(CLI::App& app);
Command RegisterEvalTransfer(CLI::App& app);
Command RegisterRender(CLI::App& app);
Command RegisterPuppet(CLI::App& app);
Command RegisterLive(CLI::App& app);
Command RegisterSelectFrames(CLI::App& app);
Command RegisterAnnotate(CLI::App& app);
Command RegisterTrainAppearance(CLI::App& app);
Command RegisterTrainAsm(CLI::App& app);
Command RegisterSelectLandmarkFrames(CLI::App& app);
Command RegisterTrainTracker(CLI::App& app);
Command RegisterEvalTracker(CLI::App& app);
Command RegisterStimuli(CLI::App& app);
Command RegisterExperiment(CLI::App& app);
Command RegisterAnalyze(CLI::App& app);
Command RegisterBatch(CLI::App& app);

}  // namespace avp::cli
