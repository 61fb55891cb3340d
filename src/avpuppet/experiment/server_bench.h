// `avpuppet bench experiment`: a class at once (class_load.h) against the experiment server in
// this process, and a participant alone on the same server as the baseline of the ratios: the
// latency of every request (p50, p95, p99, the worst) and the answers per second. The stimuli
// are placeholder files of a real stimulus's size, the database a new one on disk (every answer
// a committed, synced transaction, as in a session).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace avp::experiment {

struct ServerBenchOptions {
  std::vector<int> participants = {1, 200};  // the first is the baseline
  int workers = 256;                         // ExperimentServerOptions::workers
  int think_ms = 1500;                       // watching a stimulus and choosing
  int arrival_ms = 5000;                     // the class opens the page within this
  std::size_t stimulus_bytes = 150000;       // about one of `avpuppet stimuli`'s 2 s MP4s
  std::filesystem::path scratch;             // a folder for the databases and stimuli
};

struct ServerBenchRow {
  int participants = 0;
  double p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0;    // the session's requests
  double registration_p95_ms = 0, registration_max_ms = 0;  // all at once at the start
  double answers_per_s = 0;
  long long requests = 0;
  int failed_participants = 0;  // participants whose session failed (the first error below)
  std::string first_error;
};

// Throws std::runtime_error if the server cannot start.
std::vector<ServerBenchRow> BenchExperimentServer(const ServerBenchOptions& options);

}  // namespace avp::experiment
