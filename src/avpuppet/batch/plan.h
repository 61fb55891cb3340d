// What a batch does: its items (one step of one recording, or one speaker's model), their
// outputs, the avpuppet command each runs, and what each waits for.
//
// Steps, in the order they run: track (OUT/track/NAME.csv), then, where params or puppet is
// asked, each speaker's model from all of that speaker's recordings (OUT/models/SPEAKER.json: from
// the track CSVs when track is a step, else from the videos), then params (OUT/params/NAME.csv,
// from the track CSV where there is one) and puppet (OUT/puppet/NAME.mp4), both with the
// speaker's model.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "avpuppet/batch/manifest.h"

namespace avp::batch {

// "track", "model", "params", "puppet".
using StepName = std::string;

struct Item {
  std::string id;  // "track/NAME", "model/SPEAKER", ...: unique
  StepName step;
  std::string speaker;
  std::string recording;  // its name; empty for a model
  std::filesystem::path output;
  std::vector<std::string> args;              // the avpuppet command line after the binary
  std::vector<std::string> after;             // ids of the items that must be done first
  std::vector<std::filesystem::path> videos;  // the recordings it covers (for video hours)
  std::string labels;  // the recording's label columns, "column=value;..." (empty for a model)
};

// A deterministic share of a manifest, for running it in N pieces (a Slurm job array): shard
// K of N (1-based). Whole speakers are shared out when a step needs their model (all their
// recordings go to one shard); recordings otherwise. By sorted speaker (or recording) name,
// round robin.
struct Shard {
  int k = 1, n = 1;
};

// "K/N", 1 <= K <= N. Throws std::invalid_argument (one line) otherwise.
Shard ParseShard(const std::string& text);

// "track,params,puppet" -> the steps, in run order whatever the given order; throws
// std::invalid_argument (one line) for an unknown or repeated step, or none.
std::vector<StepName> ParseSteps(const std::string& text);

struct PlanOptions {
  std::vector<StepName> steps;  // ParseSteps
  std::filesystem::path out;
  // Options passed on to each step's command ("track", "model" (train-model), "params",
  // "puppet"), after its own.
  std::map<StepName, std::vector<std::string>> step_args;
  Shard shard;
};

// The items of `manifest` in this shard, each after what it needs.
std::vector<Item> PlanBatch(const Manifest& manifest, const PlanOptions& options);

}  // namespace avp::batch
