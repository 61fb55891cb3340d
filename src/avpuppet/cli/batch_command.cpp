// avpuppet batch: a corpus manifest through the pipeline's steps, resumable; see
// batch/batch_job.h.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "avpuppet/batch/batch_job.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/core/atomic_file.h"

namespace avp::cli {
namespace {

struct BatchFlags {
  std::string manifest;
  std::string output;
  std::string steps = "track,params";
  int jobs = 1;
  bool retry_failed = false;
  std::string shard = "1/1";
  std::map<std::string, std::string> step_args;  // step -> its options, one string
  bool quiet = false;
  std::string slurm_script;
  int slurm_tasks = 10;
  std::string slurm_time = "24:00:00";
  std::string slurm_partition;
  int merge_shards = 0;
};

std::vector<std::string> Words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// The batch's progress line on a terminal: items done of all, failed, running, rate, time left.
void PrintProgress(const batch::BatchProgress& p) {
  static double last = -1.0;
  const bool end = p.done + p.failed == p.total;
  if (p.elapsed_s - last < 0.5 && !end) return;
  last = p.elapsed_s;
  char rate[80] = "";
  if (p.done_this_run > 0 && p.elapsed_s > 0.5) {
    const double per_s = p.done_this_run / p.elapsed_s;
    const int left = p.total - p.done - p.failed;
    std::snprintf(rate, sizeof rate, ", %.2f items/s, %.0f s left", per_s, left / per_s);
  }
  std::fprintf(stderr, "\rbatch: %d/%d items done, %d failed, %d running%s\033[K", p.done, p.total,
               p.failed, p.running, rate);
  std::fflush(stderr);
}

int RunBatchCommand(const BatchFlags& f) {
  batch::BatchOptions o;
  o.plan.steps = batch::ParseSteps(f.steps);
  o.plan.out = f.output;
  o.plan.shard = batch::ParseShard(f.shard);
  for (const auto& [step, args] : f.step_args) o.plan.step_args[step] = Words(args);
  o.jobs = f.jobs;
  o.retry_failed = f.retry_failed;
  std::error_code ec;
  o.binary = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the avpuppet binary (/proc/self/exe)");
  // The manifest first, whole: every bad row before any work.
  const batch::Manifest manifest = batch::ReadManifest(f.manifest);
  if (!f.slurm_script.empty()) {
    batch::SlurmOptions slurm;
    slurm.binary = o.binary;
    slurm.manifest = f.manifest;
    slurm.out = f.output;
    slurm.shards = f.slurm_tasks;
    slurm.cpus_per_task = f.jobs;
    slurm.time_limit = f.slurm_time;
    slurm.partition = f.slurm_partition;
    slurm.batch_args = {"--steps", f.steps};
    if (f.retry_failed) slurm.batch_args.push_back("--retry-failed");
    for (const auto& [step, args] : f.step_args)
      if (!args.empty())
        slurm.batch_args.insert(slurm.batch_args.end(), {"--" + step + "-args", args});
    batch::PlanBatch(manifest,
                     o.plan);  // a plan that cannot be made fails here, not on the cluster
    WriteFileAtomically(f.slurm_script, batch::SlurmScript(slurm));
    std::filesystem::permissions(f.slurm_script, std::filesystem::perms::owner_exec,
                                 std::filesystem::perm_options::add);
    if (!f.quiet)
      std::printf("wrote %s: %d array tasks of %d CPUs; bash %s submits them and the merge\n",
                  f.slurm_script.c_str(), f.slurm_tasks, f.jobs, f.slurm_script.c_str());
    return 0;
  }
  if (f.merge_shards > 0) {
    const batch::BatchSummary s = batch::MergeShards(manifest, o.plan, f.merge_shards);
    const std::string text = batch::SummaryText(s);
    WriteFileAtomically(std::filesystem::path(f.output) / "summary.txt", text);
    WriteFileAtomically(batch::ItemsFile(f.output, {}), batch::ItemsCsv(manifest, s.rows));
    if (!f.quiet) std::fputs(text.c_str(), stdout);
    return s.failed > 0 || s.pending > 0 ? 1 : 0;
  }
  const Interrupt interrupt;
  o.cancelled = [&interrupt] { return interrupt.interrupted(); };
  const bool show = !f.quiet && ::isatty(2);
  if (show) o.progress = PrintProgress;
  const batch::BatchSummary s = batch::RunBatch(manifest, o);
  if (show) std::fputc('\n', stderr);
  const std::string text = batch::SummaryText(s);
  WriteFileAtomically(batch::SummaryFile(f.output, o.plan.shard), text);
  WriteFileAtomically(batch::ItemsFile(f.output, o.plan.shard), batch::ItemsCsv(manifest, s.rows));
  if (!f.quiet) std::fputs(text.c_str(), stdout);
  if (s.interrupted) {
    std::fprintf(stderr, "batch: interrupted; %d items not run (run the same command again)\n",
                 s.pending);
    return 130;
  }
  if (s.failed > 0) {
    std::fprintf(stderr, "batch: %d of %d items failed (logs in %s/logs; --retry-failed)\n",
                 s.failed, s.items, f.output.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Command RegisterBatch(CLI::App& app) {
  auto f = std::make_shared<BatchFlags>();
  CLI::App* b = app.add_subcommand(
      "batch",
      "A corpus through the steps, one recording per manifest row: each speaker's model from all "
      "their recordings, then every recording with it; resumable (OUT/batch.sqlite), in worker "
      "processes");
  b->add_option("manifest", f->manifest,
                "CSV with columns path (a video) and speaker, optionally name (the outputs' "
                "name; default the video's), other columns kept as labels")
      ->required()
      ->check(CLI::ExistingFile);
  b->add_option("-o,--output", f->output,
                "Folder for the outputs (track/, models/, params/, puppet/), the logs, "
                "batch.sqlite and summary.txt; a second run of the same command resumes it")
      ->required();
  b->add_option("--steps", f->steps,
                "Comma-separated: track (landmark CSVs), params (parameter CSVs), puppet (avatar "
                "videos); params and puppet use each speaker's model, trained first")
      ->capture_default_str();
  b->add_option("--jobs", f->jobs, "Worker processes at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  b->add_flag("--retry-failed", f->retry_failed, "Run the items that failed before again");
  b->add_option("--shard", f->shard,
                "K/N: this run's deterministic share of the manifest (whole speakers when a "
                "model is needed), e.g. one Slurm array task's")
      ->capture_default_str();
  for (const char* step : {"track", "model", "params", "puppet"}) {
    b->add_option(
        std::string("--") + step + "-args", f->step_args[step],
        std::string("Options for each ") + (std::string(step) == "model" ? "train-model" : step) +
            " command, in one string, e.g. --" + step + "-args \"" +
            (std::string(step) == "puppet" ? "--avatar builtin" : "--backend auto") + "\"");
  }
  b->add_option("--slurm-script", f->slurm_script,
                "Write an sbatch job-array script for this batch instead of running it: one task "
                "per shard (--slurm-tasks), each of --jobs CPUs; 'bash FILE' submits the array and "
                "the merge after it");
  b->add_option("--slurm-tasks", f->slurm_tasks, "The array's tasks (shards)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  b->add_option("--slurm-time", f->slurm_time, "Each task's time limit")->capture_default_str();
  b->add_option("--slurm-partition", f->slurm_partition,
                "The Slurm partition (default: the cluster's)");
  b->add_option("--merge-shards", f->merge_shards,
                "Merge N shards' state databases (OUT/shards/) into OUT/summary.txt: the array's "
                "last step")
      ->check(CLI::Range(1, 100000));
  b->add_flag("-q,--quiet", f->quiet, "No progress or summary");
  return [f] { return RunBatchCommand(*f); };
}

}  // namespace avp::cli
