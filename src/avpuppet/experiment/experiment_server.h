// `avpuppet experiment serve`: the identification experiment as a local web server. The page
// (experiment_page.html on jsPsych, compiled in) checks the browser, shows the consent page,
// registers the participant, shows the instructions, calibrates the volume, runs the headphone
// screening (headphone_screen.h), then their session trial by trial; the database
// (experiment_db.h) is the only state, so a reload, a lost connection or a restarted server
// resumes at the first unanswered screening trial or trial.
//
// Routes (JSON bodies; errors are 4xx/5xx with {"error": "..."}):
//   GET  /                     the page
//   GET  /assets/NAME          the page's scripts and style (jsPsych, its plugins, marked)
//   GET  /api/config           what the page shows before registering: {"consent", "instructions"
//                              (each null or {"format": "html"|"markdown", "text"}), "keys",
//                              "words" (every page word), "headphone_check", "time_limit_ms"}
//   GET  /api/calibration.wav  the volume calibration noise
//   POST /api/register         {"participant": "ID"} or {} for a generated id, with
//                              "consent": true when there is a consent page, "browser": what
//                              the browser check measured (stored as it is, for the report) ->
//                              201 {"participant", "group", "token"}; 409 if the id is taken;
//                              429 past the address's registrations per minute, 503 past the
//                              run's (ExperimentServerOptions)
//   GET  /api/state            the participant's phase ("headphones", "trials", "done",
//                              "excluded") and next screening trial or trial   [participant]
//   GET  /api/headphones/N.wav the sound of screening trial N, only while it is the next one
//                                                                               [participant]
//   POST /api/headphones       {"trial", "response": 1..3} -> the next state, as /api/answer
//                                                                               [participant]
//   GET  /api/stimulus/SEQ     the video of trial SEQ, only while it is the next one [participant]
//   POST /api/answer           {"seq", "response": "d" | null, "rt_ms": 812 | null} -> the next
//                              state; a repeat of a recorded answer is acknowledged ("duplicate")
//                              and not recorded again; 409 if SEQ is not the next trial
//                                                                               [participant]
//   GET  /api/admin/status     participants and their progress                  [admin]
//   GET  /api/admin/answers.csv  the answers in answers.csv format             [admin]
// [participant]: "Authorization: Bearer TOKEN" with the token from /api/register; a token only
// ever reaches its own participant's trials. [admin]: the same header with the admin token.
// Missing or wrong tokens get 401. POSTs must be application/json (no cross-site simple posts).
// On a loopback host, requests must name it in their Host header (127.0.0.1:PORT,
// localhost:PORT or [::1]:PORT), else 403: a web page that re-points its own domain at
// 127.0.0.1 (DNS rebinding) cannot register or answer.
// An answer is acknowledged (200) only after its transaction has committed.
//
// Thread safety: as annotate::AnnotationServer: Bind() and Serve() from one thread, Stop() from
// any; requests run on httplib's worker threads, the database serialises them.
#pragma once

#include <atomic>
#include <chrono>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "avpuppet/experiment/experiment_db.h"
#include "avpuppet/experiment/experiment_page.h"
#include "avpuppet/experiment/manifest.h"
#include "avpuppet/http/http_server.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace avp::experiment {

struct ExperimentServerOptions {
  std::string host = "127.0.0.1";  // address to listen on
  int port = 8080;                 // 0 picks a free one
  std::string admin_token;         // guards /api/admin/*; at least 16 characters
  // Participants served at once: each browser's kept-alive connection holds one worker thread
  // (http::ServerOptions), so a class up to this size never waits for another's connection.
  int workers = 256;
  // Registrations one run of the server accepts (a class, not a crowd); more get 503.
  int max_registrations = 1000;
  // Registrations per client address per minute (0: no limit); more get 429 with Retry-After.
  // A lab's browsers each have their own address; one address registering faster is a script.
  int registrations_per_minute = 30;
  // The researcher's texts: the consent page (before registering: registering is agreeing, and
  // its time is stored) and the instructions (after registering, before the calibration).
  std::optional<PageText> consent, instructions;
  // The keyboard key of each response button, in button order ("bdg": b is the 1st button);
  // distinct printable characters, at least as many as the most consonants of a vowel.
  std::string keys = "123456789";
  // Replacements for the page's own words (ReadPageWords), e.g. a study in German.
  PageWords words;

  std::string Check() const;
};

class ExperimentServer {
 public:
  // Serves `manifest`'s videos and runs the experiment stored in `db`.
  ExperimentServer(Manifest manifest, ExperimentDb db, ExperimentServerOptions options);
  ~ExperimentServer();
  ExperimentServer(const ExperimentServer&) = delete;
  ExperimentServer& operator=(const ExperimentServer&) = delete;

  // Binds host:port and returns the port (the chosen one for port 0). Throws on failure.
  int Bind();
  void Serve();
  void Stop();

  ExperimentDb& db() { return db_; }

 private:
  void AddRoutes();
  void AddPageRoutes();         // the page, its assets, config, calibration sound
  void AddParticipantRoutes();  // register, state, headphones, stimulus, answer
  void AddAdminRoutes();        // status, answers.csv
  // The handlers behind the participant routes.
  void Register(const httplib::Request& request, httplib::Response& response);
  void ServeStimulus(const httplib::Request& request, httplib::Response& response);
  void RecordAnswer(const httplib::Request& request, httplib::Response& response);
  void ServeHeadphoneSound(const httplib::Request& request, httplib::Response& response);
  void RecordHeadphoneAnswer(const httplib::Request& request, httplib::Response& response);
  // The participant whose token the request carries; nullopt after replying 401.
  std::optional<Participant> Authenticate(const httplib::Request& request,
                                          httplib::Response& response);
  bool AuthenticateAdmin(const httplib::Request& request, httplib::Response& response) const;
  std::string StateJson(const Participant& participant);

  const Manifest manifest_;
  ExperimentDb db_;
  const ExperimentServerOptions options_;
  const PageWords words_;  // the defaults with options_.words over them
  // The screening's sounds, made once: one per arrangement (quiet tone, antiphase tone).
  const std::map<std::pair<int, int>, std::string> headphone_sounds_;
  std::unique_ptr<httplib::Server> http_;
  std::atomic<int> port_{0};  // the port bound
  // Registrations of this run: how many, and when, per client address (the last minute's).
  std::mutex registrations_mutex_;
  int registrations_ = 0;
  std::map<std::string, std::deque<std::chrono::steady_clock::time_point>> recent_registrations_;
  http::ServeState serve_state_;
};

}  // namespace avp::experiment
