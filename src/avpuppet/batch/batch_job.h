// avpuppet batch: a corpus through the pipeline's steps, resumable, in worker processes.
//
// Each item runs as its own avpuppet process (the binary's own subcommand, its output written
// under a temporary name and renamed by that command), so a crash of one item is that item's
// failure, not the batch's. Up to `jobs` run at once, each in its own process group and ended
// with the batch (PR_SET_PDEATHSIG), its stdout and stderr in OUT/logs/STEP/NAME.log. The state
// of every item is in OUT/batch.sqlite (state_db.h), so running the same command again skips what
// is done and a killed run loses at most the items in flight.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/batch/manifest.h"
#include "avpuppet/batch/plan.h"
#include "avpuppet/batch/state_db.h"

namespace avp::batch {

struct BatchProgress {
  int total = 0;  // items in this run (this shard)
  int done = 0;   // of them, done (before this run too)
  int failed = 0;
  int running = 0;
  int done_this_run = 0;  // for the rate
  double elapsed_s = 0.0;
};

struct BatchOptions {
  PlanOptions plan;
  std::filesystem::path binary;  // the avpuppet binary the items run (/proc/self/exe)
  int jobs = 1;
  bool retry_failed = false;
  // Polled between items: true ends the batch, its running items stopped (SIGTERM) and pending.
  std::function<bool()> cancelled;
  std::function<void(const BatchProgress&)> progress;
};

// One step's figures, over the items of this run's plan that are done.
struct StepSummary {
  StepName step;
  int done = 0, failed = 0, pending = 0;
  double video_hours = 0.0;  // of the done items' recordings
  double cpu_seconds = 0.0, wall_seconds = 0.0;
  long max_rss_kb = 0;  // the largest peak memory of an item's process (or of one it waited for)
  double CpuSecondsPerVideoHour() const { return video_hours > 0 ? cpu_seconds / video_hours : 0; }
};

struct BatchSummary {
  int items = 0, done = 0, failed = 0, pending = 0;
  int done_before = 0;  // done already when this run started
  int recordings = 0;
  double video_hours = 0.0;  // of the plan's recordings
  double seconds = 0.0;      // this run, wall
  bool interrupted = false;
  std::vector<StepSummary> steps;  // in run order: track, model, params, puppet
  std::vector<ItemRow> failures;   // the failed items, with their errors
  std::vector<ItemRow> rows;       // every item
};

// The state database of `shard` in `out`: OUT/batch.sqlite for the whole manifest, else
// OUT/shards/K-of-N.sqlite (the shards share the output folders: their items are disjoint).
std::filesystem::path StateDbFile(const std::filesystem::path& out, const Shard& shard);
// Its summary: OUT/summary.txt, else OUT/shards/K-of-N.summary.txt.
std::filesystem::path SummaryFile(const std::filesystem::path& out, const Shard& shard);

// Runs the plan of `manifest` (ReadManifest) as `options` say. Throws std::runtime_error (one
// line) when OUT cannot be made or its database opened; an item's failure is in the summary.
BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& options);

// The summary as text: counts, video hours, and per step CPU seconds per hour of video.
std::string SummaryText(const BatchSummary& summary);

// One row per item for pandas or R: id, step, speaker, recording, the manifest's label columns,
// state, error, output, attempts, wall_s, cpu_s, video_s, max_rss_mb.
std::string ItemsCsv(const Manifest& manifest, const std::vector<ItemRow>& rows);
// Where a run writes it: OUT/items.csv, else OUT/shards/K-of-N.items.csv.
std::filesystem::path ItemsFile(const std::filesystem::path& out, const Shard& shard);

// The summary of the items `rows` (from one or several shards' databases), as RunBatch makes it
// for its own items.
BatchSummary SummaryOf(const std::vector<ItemRow>& rows);

// The Slurm array's final merge: the summary of all `n` shards' databases in `out`, checked
// against the whole manifest's plan (an item no shard holds, or one two shards hold, is an
// error). Throws std::runtime_error (one line) for a missing shard database.
BatchSummary MergeShards(const Manifest& manifest, const PlanOptions& plan, int n);

struct SlurmOptions {
  std::filesystem::path binary, manifest, out;
  std::vector<std::string> batch_args;  // the batch's own options, repeated in each task
  int shards = 1;
  int cpus_per_task = 1;  // each task's --jobs
  std::string time_limit = "24:00:00";
  std::string partition;  // empty: the cluster's default
};

// An sbatch script for a job array, one task per shard. `sbatch FILE` submits the array;
// `bash FILE` submits the array and, after it (afterany), the merge that writes OUT/summary.txt.
// Logs per task in OUT/logs/slurm/. Resubmitting it resumes: done items are skipped.
std::string SlurmScript(const SlurmOptions& options);

}  // namespace avp::batch
