#include "avpuppet/experiment/server_bench.h"

#include <httplib.h>

#include <chrono>
#include <thread>

#include "avpuppet/core/statistics.h"
#include "avpuppet/experiment/class_load.h"
#include "avpuppet/experiment/experiment_server.h"
#include "avpuppet/experiment/placeholder_manifest.h"

namespace avp::experiment {

namespace fs = std::filesystem;

std::vector<ServerBenchRow> BenchExperimentServer(const ServerBenchOptions& options) {
  PlaceholderDesign stimuli;
  stimuli.file_bytes = options.stimulus_bytes;
  const Manifest manifest =
      ReadManifest(WritePlaceholderManifest(options.scratch / "stimuli", stimuli));
  std::vector<ServerBenchRow> rows;
  for (const int participants : options.participants) {
    const fs::path db = options.scratch / ("bench-" + std::to_string(participants) + ".sqlite");
    fs::remove(db);
    ExperimentServerOptions server_options;
    server_options.port = 0;
    server_options.admin_token = RandomToken();
    server_options.workers = options.workers;
    server_options.registrations_per_minute = 0;  // the whole class from 127.0.0.1
    ExperimentServer server(manifest, ExperimentDb::Create(db, manifest, {.repetitions = 1}),
                            server_options);
    const int port = server.Bind();
    std::thread serving([&] { server.Serve(); });
    // The class starts once the server accepts: its worker threads are made first (256 of them
    // take tens of milliseconds), and a registration sent before would count that wait.
    httplib::Client probe("127.0.0.1", port);
    for (int attempt = 0; attempt < 500 && !probe.Get("/"); ++attempt)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const ClassLoad load = RunClass({.port = port,
                                     .participants = participants,
                                     .think_ms = options.think_ms,
                                     .arrival_ms = options.arrival_ms});
    server.Stop();
    serving.join();
    ServerBenchRow row;
    row.participants = participants;
    row.p50_ms = Percentile(load.latencies_ms, 50);
    row.p95_ms = Percentile(load.latencies_ms, 95);
    row.p99_ms = Percentile(load.latencies_ms, 99);
    row.max_ms = Percentile(load.latencies_ms, 100);
    row.registration_p95_ms = Percentile(load.registration_ms, 95);
    row.registration_max_ms = Percentile(load.registration_ms, 100);
    row.answers_per_s = load.seconds > 0 ? double(load.answers) / load.seconds : 0.0;
    row.requests = static_cast<long long>(load.latencies_ms.size());
    for (const ClassParticipant& p : load.participants) {
      if (p.error.empty()) continue;
      if (row.failed_participants++ == 0) row.first_error = p.error;
    }
    rows.push_back(row);
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);
  }
  return rows;
}

}  // namespace avp::experiment
