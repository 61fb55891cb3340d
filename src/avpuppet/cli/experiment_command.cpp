// avpuppet experiment serve|export|status: the identification experiment of the paper's
// section 4 (experiment/experiment_server.h, experiment/experiment_db.h).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/serve_until_signal.h"
#include "avpuppet/experiment/answers_csv.h"
#include "avpuppet/experiment/experiment_db.h"
#include "avpuppet/experiment/experiment_page.h"
#include "avpuppet/experiment/experiment_server.h"
#include "avpuppet/experiment/headphone_screen.h"

namespace avp::cli {
namespace {

struct ServeFlags {
  std::string manifest, db;
  std::vector<std::string> groups;
  double time_limit_s = 4.0;
  std::string headphone_check = "flag";
  std::string consent, instructions, page_words;
  experiment::DesignOptions design;
  experiment::ExperimentServerOptions server;
};

int RunServe(ServeFlags& f) {
  if (!f.groups.empty()) {
    f.design.groups.clear();
    for (const std::string& spec : f.groups)
      f.design.groups.push_back(experiment::ParseGroup(spec));
  }
  f.design.time_limit_ms = static_cast<int>(std::lround(f.time_limit_s * 1000.0));
  const std::optional<experiment::HeadphoneRule> rule =
      experiment::ParseHeadphoneRule(f.headphone_check);
  if (!rule)
    throw std::runtime_error("--headphone-check must be flag, exclude or off, not '" +
                             f.headphone_check + "'");
  f.design.headphone_check = *rule;
  if (!f.consent.empty()) f.server.consent = experiment::ReadPageText(f.consent);
  if (!f.instructions.empty()) f.server.instructions = experiment::ReadPageText(f.instructions);
  if (!f.page_words.empty()) f.server.words = experiment::ReadPageWords(f.page_words);
  const bool generated = f.server.admin_token.empty();
  if (generated) f.server.admin_token = experiment::RandomToken();
  experiment::Manifest manifest = experiment::ReadManifest(f.manifest);
  const std::size_t stimuli = manifest.stimuli.size();
  experiment::ExperimentServer server(
      manifest, experiment::ExperimentDb::Create(f.db, manifest, f.design), f.server);
  const int port = server.Bind();
  const std::string url = "http://" + f.server.host + ":" + std::to_string(port) + "/";
  // Tests read the URL and the token from these lines: keep their shape.
  std::printf("experiment: serving %zu stimuli at %s (Ctrl-C to stop)\n", stimuli, url.c_str());
  std::printf("experiment: admin token %s%s\n", f.server.admin_token.c_str(),
              generated ? " (generated; pass --admin-token to choose one)" : "");
  std::printf("experiment: status: curl -H 'Authorization: Bearer TOKEN' %sapi/admin/status\n",
              url.c_str());
  std::fflush(stdout);

  ServeUntilSignal([&] { server.Serve(); }, [&] { server.Stop(); });
  const std::vector<experiment::Progress> progress = server.db().ListProgress();
  int answers = 0;
  for (const experiment::Progress& p : progress) answers += p.answered;
  std::fprintf(stderr, "experiment: stopped; %zu participants, %d answers in %s\n", progress.size(),
               answers, f.db.c_str());
  return 0;
}

struct ExportFlags {
  std::string db, output;
};

int RunExport(const ExportFlags& f) {
  experiment::ExperimentDb db = experiment::ExperimentDb::Open(f.db);
  const std::vector<experiment::AnswerRow> rows = db.Answers();
  experiment::WriteAnswersCsv(f.output, rows);
  std::set<std::string> participants;
  for (const experiment::AnswerRow& r : rows) participants.insert(r.participant);
  std::printf("experiment export: %zu answers of %zu participants to %s\n", rows.size(),
              participants.size(), f.output.c_str());
  return 0;
}

int RunStatus(const std::string& path) {
  experiment::ExperimentDb db = experiment::ExperimentDb::Open(path);
  const std::vector<experiment::Progress> progress = db.ListProgress();
  const bool exclude = db.design().headphone_check == experiment::HeadphoneRule::kExclude;
  std::printf("%-20s %-10s %9s %8s  %-14s %s\n", "participant", "group", "answered", "replayed",
              "headphones", "registered (UTC)");
  int done = 0, excluded = 0;
  for (const experiment::Progress& p : progress) {
    std::string headphones(experiment::HeadphoneStatusName(p.headphones));
    if (p.headphones == experiment::HeadphoneStatus::kPassed ||
        p.headphones == experiment::HeadphoneStatus::kFailed)
      headphones += " " + std::to_string(p.headphones_correct) + "/" +
                    std::to_string(experiment::HeadphoneScreenOptions().trials);
    std::printf("%-20s %-10s %4d/%-4d %8d  %-14s %s\n", p.participant.c_str(), p.group.c_str(),
                p.answered, p.total, p.replayed, headphones.c_str(), p.registered_at.c_str());
    const bool out = exclude && p.headphones == experiment::HeadphoneStatus::kFailed;
    done += p.answered == p.total && !out;
    excluded += out;
  }
  std::printf("%zu participants, %d finished, %d excluded by the headphone screening\n",
              progress.size(), done, excluded);
  return 0;
}

}  // namespace

Command RegisterExperiment(CLI::App& app) {
  CLI::App* c = app.add_subcommand(
      "experiment", "The identification experiment: serve it in the browser, export the answers");
  c->require_subcommand(1);

  auto serve = std::make_shared<ServeFlags>();
  CLI::App* s = c->add_subcommand(
      "serve",
      "Run the experiment as a local web server: participants register, practise, then one "
      "block per vowel; answers go to an SQLite database");
  s->add_option("--manifest", serve->manifest, "Stimulus manifest (manifest.csv)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--db", serve->db, "SQLite database: created if new, resumed if it exists")
      ->required();
  s->add_option("--host", serve->server.host, "Address to listen on")->capture_default_str();
  s->add_option("--port", serve->server.port, "TCP port; 0 picks a free one")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  s->add_option("--admin-token", serve->server.admin_token,
                "Token for the status and export routes (16+ characters); generated if omitted")
      ->envname("AVP_EXPERIMENT_ADMIN_TOKEN");
  s->add_option("--workers", serve->server.workers,
                "Participants served at once (one worker thread per open browser connection)")
      ->capture_default_str();
  s->add_option("--max-participants", serve->server.max_registrations,
                "Registrations this run accepts; more are refused (503)")
      ->capture_default_str();
  s->add_option("--registrations-per-minute", serve->server.registrations_per_minute,
                "Registrations per client address per minute (0: no limit); more get 429")
      ->capture_default_str();
  s->add_option("--group", serve->groups,
                "Between-subjects group NAME=MODALITY,... (repeatable); default "
                "--group human=HAO,HAV --group avatar=AAO,AAV");
  s->add_option("--repetitions", serve->design.repetitions,
                "Presentations of each stimulus per block")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  s->add_option("--practice", serve->design.practice, "Trials in the practice block (0: none)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  s->add_option("--time-limit", serve->time_limit_s,
                "Response limit in seconds, counted from the stimulus's onset")
      ->check(CLI::Range(0.5, 600.0))
      ->capture_default_str();
  s->add_option("--headphone-check", serve->headphone_check,
                "Headphone screening before the practice (Woods et al. 2017, 6 trials, pass at "
                "5): flag keeps those who fail and marks them in answers.csv, exclude ends "
                "their session, off skips it")
      ->capture_default_str();
  s->add_option("--consent", serve->consent,
                "Consent page shown before registering (Markdown .md or HTML .html, UTF-8, any "
                "language); registering means agreeing")
      ->check(CLI::ExistingFile);
  s->add_option("--instructions", serve->instructions,
                "Instructions shown after registering, before the volume calibration (Markdown "
                ".md or HTML .html)")
      ->check(CLI::ExistingFile);
  s->add_option("--page-words", serve->page_words,
                "The page's own words in another language: a JSON object replacing any of "
                "src/avpuppet/experiment/experiment_page_words.json's")
      ->check(CLI::ExistingFile);
  s->add_option("--keys", serve->server.keys,
                "Keyboard key of each response button, in button order (e.g. bdgvz); the "
                "buttons work too")
      ->capture_default_str();

  auto export_flags = std::make_shared<ExportFlags>();
  CLI::App* e = c->add_subcommand("export", "Write every answer to a CSV file (answers format)");
  e->add_option("--db", export_flags->db, "The experiment's SQLite database")->required();
  e->add_option("-o,--output", export_flags->output, "answers.csv to write")->required();

  auto status_db = std::make_shared<std::string>();
  CLI::App* st = c->add_subcommand("status", "Participants and their progress");
  st->add_option("--db", *status_db, "The experiment's SQLite database")->required();

  return [=] {
    if (s->parsed()) return RunServe(*serve);
    if (e->parsed()) return RunExport(*export_flags);
    return RunStatus(*status_db);
  };
}

}  // namespace avp::cli
