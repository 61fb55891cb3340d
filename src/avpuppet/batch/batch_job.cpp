#include "avpuppet/batch/batch_job.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "avpuppet/video/video_source.h"

namespace avp::batch {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double Seconds(const timeval& t) { return t.tv_sec + t.tv_usec / 1e6; }

// The last non-empty line of an item's log: its command's one-line error.
std::string LastLineOf(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  // A progress line rewritten in place ends with the last rewrite.
  if (const std::size_t cr = last.rfind('\r'); cr != std::string::npos) last = last.substr(cr + 1);
  if (last.size() > 300) last = last.substr(0, 300) + "...";
  return last;
}

// A video's length in seconds, from its container; 0 when it cannot be read (the item's own
// command then says why).
double VideoSeconds(const fs::path& path) {
  try {
    video::SourceOptions source;
    source.path = path.string();
    const video::StreamInfo info = video::VideoSource::Open(source)->Info();
    if (info.frame_count && info.native_fps > 0) return *info.frame_count / info.native_fps;
  } catch (const std::exception&) {
  }
  return 0.0;
}

struct Running {
  const Item* item = nullptr;
  Clock::time_point start;
  fs::path log;
};

// Starts `item` as a child process of its own group that dies with us. Returns its pid.
pid_t Launch(const fs::path& binary, const Item& item, const fs::path& log) {
  std::vector<std::string> args = {binary.string()};
  args.insert(args.end(), item.args.begin(), item.args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log_name = log.string();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    ::setpgid(0, 0);  // Ctrl-C on the terminal reaches the batch, which stops its items itself
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(125);
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(log_name.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execv(argv[0], argv.data());
    const char message[] = "avpuppet batch: cannot run the avpuppet binary\n";
    [[maybe_unused]] const ssize_t ignored = ::write(2, message, sizeof message - 1);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here, so that it holds before the child runs
  return pid;
}

}  // namespace

BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& options) {
  const auto start = Clock::now();
  if (options.jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
  const fs::path& out = options.plan.out;
  const std::vector<Item> plan = PlanBatch(manifest, options.plan);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw std::runtime_error(out.string() + ": cannot make the folder (" + ec.message() + ")");
  std::set<StepName> steps;
  for (const Item& item : plan) steps.insert(item.step);
  for (const StepName& step : steps) {
    for (const char* folder : {"logs/", ""}) {
      fs::create_directories(out / (std::string(folder) + (step == "model" ? "models" : step)), ec);
      if (ec)
        throw std::runtime_error(out.string() + ": cannot make its folders (" + ec.message() + ")");
    }
  }
  if (options.plan.shard.n > 1) {
    fs::create_directories(out / "shards", ec);
    if (ec) throw std::runtime_error(out.string() + ": cannot make shards/ (" + ec.message() + ")");
  }
  StateDb db(StateDbFile(out, options.plan.shard));
  BatchSummary summary;
  summary.done_before = db.Sync(plan, options.retry_failed);

  std::map<std::string, const Item*> by_id;
  for (const Item& item : plan) by_id[item.id] = &item;
  // Every item's state, read once (the database also holds other shards' or older plans' items).
  std::map<std::string, ItemState> state;
  for (const ItemRow& row : db.All())
    if (by_id.count(row.id)) state[row.id] = row.state;
  std::map<fs::path, double> video_seconds;
  const auto video_of = [&](const Item& item) {
    double total = 0.0;
    for (const fs::path& v : item.videos) {
      auto it = video_seconds.find(v);
      if (it == video_seconds.end()) it = video_seconds.emplace(v, VideoSeconds(v)).first;
      total += it->second;
    }
    return total;
  };

  std::map<pid_t, Running> running;
  std::set<std::string> signalled;  // items that ended by a signal or were interrupted
  BatchProgress progress;
  progress.total = static_cast<int>(plan.size());
  const auto count = [&] {
    progress.done = progress.failed = 0;
    for (const auto& [id, s] : state) {
      progress.done += s == ItemState::kDone;
      progress.failed += s == ItemState::kFailed;
    }
    progress.running = static_cast<int>(running.size());
    progress.elapsed_s = Since(start);
    if (options.progress) options.progress(progress);
  };
  const auto finish = [&](pid_t pid, int status, const rusage& usage) {
    const Running r = running.at(pid);
    running.erase(pid);
    const Usage used{Since(r.start), Seconds(usage.ru_utime) + Seconds(usage.ru_stime),
                     usage.ru_maxrss};
    std::error_code exists_ec;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok && fs::exists(r.item->output, exists_ec)) {
      db.SetDone(r.item->id, used);
      state[r.item->id] = ItemState::kDone;
      ++progress.done_this_run;
      return;
    }
    std::string error;
    if (WIFSIGNALED(status)) {
      error = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
              ::strsignal(WTERMSIG(status)) + ")";
    } else if (ok) {
      error = "exited 0 without writing " + r.item->output.string();
    } else {
      error = LastLineOf(r.log);
      if (error.empty()) error = "exit code " + std::to_string(WEXITSTATUS(status));
    }
    db.SetFailed(r.item->id, error, used);
    state[r.item->id] = ItemState::kFailed;
    // Stopped rather than failed, if the batch itself is being stopped: a signal reaches the
    // items too (scancel signals every process of the job), and an item may end before the
    // batch notices.
    if (WIFSIGNALED(status) || error.find("interrupted") != std::string::npos)
      signalled.insert(r.item->id);
  };

  count();
  bool stop = false;
  while (true) {
    // Reap whatever ended.
    while (!running.empty()) {
      int status = 0;
      rusage usage{};
      const pid_t pid = ::wait4(-1, &status, WNOHANG, &usage);
      if (pid <= 0) break;
      if (running.count(pid)) finish(pid, status, usage);
    }
    if (!stop && options.cancelled && options.cancelled()) {
      stop = true;
      for (const auto& [pid, r] : running) ::kill(-pid, SIGTERM);
    }
    if (stop) {
      if (running.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    // What waited on a failure fails with it; what is ready starts.
    bool changed = true;
    while (changed) {
      changed = false;
      for (const Item& item : plan) {
        if (state[item.id] != ItemState::kPending) continue;
        for (const std::string& dep : item.after) {
          if (state[dep] != ItemState::kFailed) continue;
          db.SetFailed(item.id, "not run: " + dep + " failed");
          state[item.id] = ItemState::kFailed;
          changed = true;
          break;
        }
      }
    }
    bool waiting = false;
    for (const Item& item : plan) {
      if (static_cast<int>(running.size()) >= options.jobs) break;
      if (state[item.id] != ItemState::kPending) continue;
      const bool ready = std::all_of(item.after.begin(), item.after.end(), [&](const auto& dep) {
        return state[dep] == ItemState::kDone;
      });
      if (!ready) {
        waiting = true;
        continue;
      }
      db.SetVideoSeconds(item.id, video_of(item));
      const fs::path log =
          out / "logs" / (item.step == "model" ? "models" : item.step) /
          ((item.recording.empty() ? FileNameOf(item.speaker) : item.recording) + ".log");
      db.SetRunning(item.id);
      state[item.id] = ItemState::kRunning;
      const pid_t pid = Launch(options.binary, item, log);
      running[pid] = {&item, Clock::now(), log};
    }
    count();
    if (running.empty() && !waiting) break;
    if (running.empty() && waiting) {
      // Nothing runs and nothing can start: a dependency outside this plan (cannot happen with
      // PlanBatch's plans), so give up on those items rather than wait for ever.
      for (const Item& item : plan)
        if (state[item.id] == ItemState::kPending) {
          db.SetFailed(item.id, "not run: what it needs is not in this batch");
          state[item.id] = ItemState::kFailed;
        }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Items stopped by a cancel go back to pending, and so do those that failed only because
  // they were stopped with it: the next run starts them again. What waited on them too.
  if (stop) {
    for (const Item& item : plan) {
      const bool waited = state[item.id] == ItemState::kFailed &&
                          std::any_of(item.after.begin(), item.after.end(),
                                      [&](const std::string& dep) { return signalled.count(dep); });
      if (state[item.id] == ItemState::kRunning || signalled.count(item.id) || waited) {
        db.SetPending(item.id);
        state[item.id] = ItemState::kPending;
        signalled.insert(item.id);
      }
    }
  }
  count();

  std::map<std::string, ItemRow> stored;  // read once, then in the plan's order
  for (ItemRow& row : db.All()) stored.emplace(row.id, std::move(row));
  std::vector<ItemRow> rows;
  for (const Item& item : plan) rows.push_back(std::move(stored.at(item.id)));
  BatchSummary merged = SummaryOf(rows);
  merged.done_before = summary.done_before;
  merged.interrupted = stop;
  merged.seconds = Since(start);
  return merged;
}

namespace {
// A CSV cell: quoted (quotes doubled) when it holds a comma, a quote or a line break.
std::string Cell(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

std::string ItemsCsv(const Manifest& manifest, const std::vector<ItemRow>& rows) {
  std::map<std::string, const Recording*> by_name;
  for (const Recording& r : manifest.recordings) by_name[r.name] = &r;
  std::string out = "id,step,speaker,recording";
  for (const std::string& column : manifest.label_columns) out += "," + Cell(column);
  out += ",state,error,output,attempts,wall_s,cpu_s,video_s,max_rss_mb\n";
  for (const ItemRow& row : rows) {
    out += Cell(row.id) + "," + row.step + "," + Cell(row.speaker) + "," + Cell(row.recording);
    const auto it = by_name.find(row.recording);
    for (std::size_t c = 0; c < manifest.label_columns.size(); ++c)
      out += "," + (it == by_name.end() ? std::string() : Cell(it->second->labels[c].second));
    char numbers[160];
    std::snprintf(numbers, sizeof numbers, ",%d,%.3f,%.3f,%.3f,%.1f", row.attempts, row.seconds,
                  row.cpu_seconds, row.video_seconds, row.max_rss_kb / 1024.0);
    out += std::string(",") + StateName(row.state) + "," + Cell(row.error) + "," +
           Cell(row.output.string()) + numbers + "\n";
  }
  return out;
}

fs::path ItemsFile(const fs::path& out, const Shard& shard) {
  if (shard.n == 1) return out / "items.csv";
  return out / "shards" /
         (std::to_string(shard.k) + "-of-" + std::to_string(shard.n) + ".items.csv");
}

fs::path StateDbFile(const fs::path& out, const Shard& shard) {
  if (shard.n == 1) return out / "batch.sqlite";
  return out / "shards" / (std::to_string(shard.k) + "-of-" + std::to_string(shard.n) + ".sqlite");
}

fs::path SummaryFile(const fs::path& out, const Shard& shard) {
  if (shard.n == 1) return out / "summary.txt";
  return out / "shards" /
         (std::to_string(shard.k) + "-of-" + std::to_string(shard.n) + ".summary.txt");
}

BatchSummary MergeShards(const Manifest& manifest, const PlanOptions& plan, int n) {
  PlanOptions whole = plan;
  whole.shard = {1, 1};
  std::set<std::string> expected;
  for (const Item& item : PlanBatch(manifest, whole)) expected.insert(item.id);
  std::map<std::string, int> shard_of;
  std::vector<ItemRow> rows;
  for (int k = 1; k <= n; ++k) {
    const fs::path file = StateDbFile(plan.out, {k, n});
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw std::runtime_error(file.string() + " is missing: shard " + std::to_string(k) + " of " +
                               std::to_string(n) + " has not run");
    StateDb db(file);
    for (ItemRow& row : db.All()) {
      if (!expected.count(row.id)) continue;  // from an older manifest
      const auto [other, fresh] = shard_of.emplace(row.id, k);
      if (!fresh)
        throw std::runtime_error(row.id + " is in shards " + std::to_string(other->second) +
                                 " and " + std::to_string(k) +
                                 ": the shards were made with other options");
      rows.push_back(std::move(row));
    }
  }
  for (const std::string& id : expected)
    if (!shard_of.count(id)) {
      ItemRow missing;
      missing.id = id;
      missing.step = id.substr(0, id.find('/'));
      rows.push_back(missing);  // pending: no shard ran it
    }
  return SummaryOf(rows);
}

namespace {
std::string ShellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

std::string SlurmScript(const SlurmOptions& o) {
  const auto q = [](const fs::path& p) { return ShellQuoted(fs::absolute(p).string()); };
  std::string args;
  for (const std::string& a : o.batch_args) args += " " + ShellQuoted(a);
  const std::string n = std::to_string(o.shards);
  std::string s;
  s += "#!/bin/bash\n";
  s += "# avpuppet batch as a Slurm job array: one task per shard of " + n + ", each resumable.\n";
  s += "#   sbatch THIS_FILE   submits the array; bash THIS_FILE submits it and the merge after "
       "it.\n";
  s += "#SBATCH --job-name=avpuppet-batch\n";
  s += "#SBATCH --array=1-" + n + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  s += "#SBATCH --time=" + o.time_limit + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  s += "#SBATCH --output=" + fs::absolute(o.out / "logs" / "slurm").string() + "/%A_%a.log\n";
  s += "set -euo pipefail\n";
  s += "binary=" + q(o.binary) + "\n";
  s += "manifest=" + q(o.manifest) + "\n";
  s += "out=" + q(o.out) + "\n";
  s += "mkdir -p \"$out/logs/slurm\"\n";
  s += "if [ -z \"${SLURM_ARRAY_TASK_ID:-}\" ]; then\n";
  s += "  array=$(sbatch --parsable \"$0\")\n";
  s += "  merge=$(sbatch --parsable --dependency=afterany:\"${array%%;*}\" "
       "--job-name=avpuppet-batch-merge --output=\"$out/logs/slurm/merge_%j.log\" "
       "--wrap=\"$(printf '%q ' \"$binary\" batch \"$manifest\" -o \"$out\"" +
       args + " --merge-shards " + n + ")\")\n";
  s += "  echo \"submitted the array $array and the merge $merge\"\n";
  s += "  exit 0\n";
  s += "fi\n";
  s += "exec \"$binary\" batch \"$manifest\" -o \"$out\"" + args +
       " --shard \"$SLURM_ARRAY_TASK_ID/" + n + "\" --jobs \"${SLURM_CPUS_PER_TASK:-" +
       std::to_string(o.cpus_per_task) + "}\" -q\n";
  return s;
}

BatchSummary SummaryOf(const std::vector<ItemRow>& rows) {
  BatchSummary s;
  std::map<std::string, StepSummary> steps;
  std::map<std::string, double> recordings;  // name -> video seconds
  for (const ItemRow& row : rows) {
    ++s.items;
    StepSummary& step = steps[row.step];
    step.step = row.step;
    switch (row.state) {
      case ItemState::kDone:
        ++s.done;
        ++step.done;
        step.video_hours += row.video_seconds / 3600.0;
        step.cpu_seconds += row.cpu_seconds;
        step.wall_seconds += row.seconds;
        step.max_rss_kb = std::max(step.max_rss_kb, row.max_rss_kb);
        break;
      case ItemState::kFailed:
        ++s.failed;
        ++step.failed;
        s.failures.push_back(row);
        break;
      default:
        ++s.pending;
        ++step.pending;
    }
    if (!row.recording.empty() && row.video_seconds > 0)
      recordings[row.recording] = std::max(recordings[row.recording], row.video_seconds);
    else if (!row.recording.empty())
      recordings.emplace(row.recording, 0.0);
  }
  s.rows = rows;
  s.recordings = static_cast<int>(recordings.size());
  for (const auto& [name, seconds] : recordings) s.video_hours += seconds / 3600.0;
  for (const char* name : {"track", "model", "params", "puppet"})
    if (steps.count(name)) s.steps.push_back(steps[name]);
  return s;
}

std::string SummaryText(const BatchSummary& s) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "%d items: %d done (%d of them before this run), %d failed, %d not run; %d "
                "recordings, %.4f hours of video (%.0f s)%s\n",
                s.items, s.done, s.done_before, s.failed, s.pending, s.recordings, s.video_hours,
                s.video_hours * 3600, s.interrupted ? "; interrupted" : "");
  out += line;
  std::snprintf(line, sizeof line, "%-8s %6s %6s %8s %12s %10s %14s %9s\n", "step", "done",
                "failed", "not run", "video hours", "CPU s", "CPU s / hour", "peak MB");
  out += line;
  for (const StepSummary& step : s.steps) {
    std::snprintf(line, sizeof line, "%-8s %6d %6d %8d %12.4f %10.1f %14.0f %9.0f\n",
                  step.step.c_str(), step.done, step.failed, step.pending, step.video_hours,
                  step.cpu_seconds, step.CpuSecondsPerVideoHour(), step.max_rss_kb / 1024.0);
    out += line;
  }
  for (const ItemRow& f : s.failures) out += "failed: " + f.id + ": " + f.error + "\n";
  return out;
}

}  // namespace avp::batch
