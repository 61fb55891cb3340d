#include "avpuppet/experiment/experiment_server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include "avpuppet/core/json_fields.h"
#include "avpuppet/experiment/answers_csv.h"
#include "avpuppet/experiment/experiment_page.h"
#include "avpuppet/experiment/headphone_screen.h"
#include "avpuppet/http/http_server.h"

namespace avp::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using http::ReplyError;

// Exceptions to replies: the client's mistakes are 4xx, anything else 500.
template <typename Handler>
void Guarded(httplib::Response& response, Handler handler) {
  http::Guarded(response, handler, [](const std::exception& e) {
    if (dynamic_cast<const NotFound*>(&e) != nullptr) return 404;
    if (dynamic_cast<const Conflict*>(&e) != nullptr) return 409;
    return 0;
  });
}

// "Bearer TOKEN" -> TOKEN; "" if absent.
std::string BearerToken(const httplib::Request& request) {
  const std::string value = request.get_header_value("Authorization");
  constexpr std::string_view kPrefix = "Bearer ";
  if (value.rfind(kPrefix, 0) != 0) return "";
  return value.substr(kPrefix.size());
}

// Compares in time independent of where they differ, so the admin token cannot be guessed
// a character at a time from response times.
bool SameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// What the page needs of a trial - not its consonant, item or condition, which would give
// the answer away in the browser's developer tools.
json TrialJson(const TrialView& t) {
  json choices = json::array();
  for (const std::string& c : t.choices)
    choices.push_back({{"consonant", c}, {"label", ChoiceLabel(t.stimulus.vowel, c)}});
  return {{"seq", t.seq},
          {"block", t.block == 0 ? json("practice") : json(t.block)},
          {"trial", t.trial},
          {"block_trials", t.block_trials},
          {"blocks", t.blocks},
          {"choices", choices},
          {"stimulus", "/api/stimulus/" + std::to_string(t.seq)}};
}

json PageTextJson(const std::optional<PageText>& text) {
  if (!text) return nullptr;
  return {{"format", PageTextFormatName(text->format)}, {"text", text->text}};
}

std::string_view PhaseName(SessionPhase phase) {
  switch (phase) {
    case SessionPhase::kHeadphones:
      return "headphones";
    case SessionPhase::kTrials:
      return "trials";
    case SessionPhase::kDone:
      return "done";
    case SessionPhase::kExcluded:
      return "excluded";
  }
  return "done";
}

}  // namespace

std::string ExperimentServerOptions::Check() const {
  if (port < 0 || port > 65535) return "port must be in 0..65535, not " + std::to_string(port);
  if (admin_token.size() < 16) return "the admin token must have at least 16 characters";
  if (host.empty()) return "no host to listen on";
  if (workers < 1 || workers > 4096)
    return "workers must be in 1..4096, not " + std::to_string(workers);
  if (max_registrations < 1) return "the registrations per run must be at least 1";
  if (registrations_per_minute < 0) return "registrations per minute must be >= 0 (0: no limit)";
  if (keys.empty()) return "no response keys";
  for (const char c : keys)
    if (c <= ' ' || c > '~')
      return "response keys must be printable ASCII characters, not '" + keys + "'";
  std::set<char> distinct;  // the page takes a key in either case
  for (const char c : keys) distinct.insert(static_cast<char>(std::tolower(c)));
  if (distinct.size() != keys.size())
    return "response keys must differ from each other (in either case): '" + keys + "'";
  return "";
}

ExperimentServer::ExperimentServer(Manifest manifest, ExperimentDb db,
                                   ExperimentServerOptions options)
    : manifest_(std::move(manifest)),
      db_(std::move(db)),
      options_(std::move(options)),
      words_(MergePageWords(options_.words)),
      headphone_sounds_([] {
        std::map<std::pair<int, int>, std::string> sounds;
        for (int quiet = 1; quiet <= 3; ++quiet)
          for (int antiphase = 1; antiphase <= 3; ++antiphase)
            if (quiet != antiphase)
              sounds[{quiet, antiphase}] = HeadphoneTrialWav({quiet, antiphase});
        return sounds;
      }()),
      http_(std::make_unique<httplib::Server>()) {
  if (const std::string error = options_.Check(); !error.empty()) throw std::runtime_error(error);
  std::set<std::string> vowels;
  for (const Stimulus& s : manifest_.stimuli) vowels.insert(s.vowel);
  for (const std::string& vowel : vowels)
    if (const std::size_t n = ConsonantsOf(manifest_.stimuli, vowel).size();
        n > options_.keys.size())
      throw std::runtime_error("vowel '" + vowel + "' has " + std::to_string(n) +
                               " consonants, one button each, but there are only " +
                               std::to_string(options_.keys.size()) + " response keys ('" +
                               options_.keys + "')");
  AddRoutes();
}

ExperimentServer::~ExperimentServer() { Stop(); }

int ExperimentServer::Bind() { return port_ = http::Bind(*http_, options_.host, options_.port); }

void ExperimentServer::Serve() { http::Serve(*http_, serve_state_); }

void ExperimentServer::Stop() { http::StopServing(*http_, serve_state_); }

std::optional<Participant> ExperimentServer::Authenticate(const httplib::Request& request,
                                                          httplib::Response& response) {
  const std::string token = BearerToken(request);
  std::optional<Participant> participant;
  if (!token.empty()) participant = db_.FindByToken(token);
  if (!participant) ReplyError(response, 401, "no valid session token: register first");
  return participant;
}

bool ExperimentServer::AuthenticateAdmin(const httplib::Request& request,
                                         httplib::Response& response) const {
  if (SameSecret(BearerToken(request), options_.admin_token)) return true;
  ReplyError(response, 401, "the admin token is required");
  return false;
}

std::string ExperimentServer::StateJson(const Participant& participant) {
  const SessionPhase phase = db_.Phase(participant.id);
  json state = {{"participant", participant.id},
                {"group", participant.group},
                {"time_limit_ms", db_.design().time_limit_ms},
                {"phase", PhaseName(phase)},
                {"done", phase == SessionPhase::kDone || phase == SessionPhase::kExcluded}};
  if (phase == SessionPhase::kHeadphones) {
    if (const std::optional<HeadphoneTrialView> h = db_.NextHeadphoneTrial(participant.id))
      state["headphones"] = {{"trial", h->trial},
                             {"trials", h->trials},
                             {"audio", "/api/headphones/" + std::to_string(h->trial) + ".wav"}};
  } else if (phase == SessionPhase::kTrials) {
    if (const std::optional<TrialView> next = db_.NextTrial(participant.id))
      state["trial"] = TrialJson(*next);
  }
  return state.dump();
}

void ExperimentServer::AddRoutes() {
  // Idle connections are closed after 2 s: a participant watching a stimulus gives their
  // worker back, and the page's next request opens a new connection.
  http::Configure(*http_, {.max_body_bytes = 1 << 16,
                           .log_name = "experiment",
                           .log_from_status = 500,
                           .workers = options_.workers,
                           .keep_alive_s = 2});
  if (http::IsLoopbackHost(options_.host)) http::RequireLoopbackHostHeader(*http_, port_);
  AddPageRoutes();
  AddParticipantRoutes();
  AddAdminRoutes();
}

void ExperimentServer::AddPageRoutes() {
  http_->Get("/", [](const httplib::Request&, httplib::Response& response) {
    http::ReplyPage(response, ExperimentPage());
  });
  // The bundled files change only with the binary: browsers keep them, and ask with the
  // ETag whether they may go on (a new binary's files replace the old ones at once).
  std::map<std::string, std::pair<const PageAsset*, std::string>> assets;
  for (const PageAsset& asset : PageAssets()) {
    json_fields::DigestBuilder digest;
    digest.Add(asset.content);
    assets[std::string(asset.name)] = {&asset, "\"" + digest.Hex() + "\""};
  }
  http_->Get(R"(/assets/([a-z0-9.-]{1,64}))",
             [assets](const httplib::Request& request, httplib::Response& response) {
               const auto found = assets.find(request.matches[1].str());
               if (found == assets.end()) return ReplyError(response, 404, "no such asset");
               const auto& [asset, etag] = found->second;
               response.set_header("Cache-Control", "no-cache");
               response.set_header("ETag", etag);
               if (request.get_header_value("If-None-Match") == etag) {
                 response.status = 304;
                 return;
               }
               response.set_content(asset->content.data(), asset->content.size(),
                                    std::string(asset->content_type));
             });
  http_->Get("/api/config", [this](const httplib::Request&, httplib::Response& response) {
    response.set_header("Cache-Control", "no-store");
    http::ReplyJson(response, {{"consent", PageTextJson(options_.consent)},
                               {"instructions", PageTextJson(options_.instructions)},
                               {"keys", options_.keys},
                               {"words", words_},
                               {"headphone_check", HeadphoneRuleName(db_.design().headphone_check)},
                               {"time_limit_ms", db_.design().time_limit_ms}});
  });
  const std::string calibration = CalibrationNoiseWav();
  http_->Get("/api/calibration.wav",
             [calibration](const httplib::Request&, httplib::Response& response) {
               response.set_content(calibration, "audio/wav");
             });
}

void ExperimentServer::AddParticipantRoutes() {
  http_->Post("/api/register",
              [this](const httplib::Request& request, httplib::Response& response) {
                Guarded(response, [&] { Register(request, response); });
              });
  http_->Get("/api/state", [this](const httplib::Request& request, httplib::Response& response) {
    Guarded(response, [&] {
      const std::optional<Participant> p = Authenticate(request, response);
      if (!p) return;
      response.set_header("Cache-Control", "no-store");
      response.set_content(StateJson(*p), http::kJsonType);
    });
  });
  http_->Get(R"(/api/headphones/(\d{1,2})\.wav)",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] { ServeHeadphoneSound(request, response); });
             });
  http_->Post("/api/headphones",
              [this](const httplib::Request& request, httplib::Response& response) {
                Guarded(response, [&] { RecordHeadphoneAnswer(request, response); });
              });
  http_->Get(R"(/api/stimulus/(\d{1,9}))",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] { ServeStimulus(request, response); });
             });
  http_->Post("/api/answer", [this](const httplib::Request& request, httplib::Response& response) {
    Guarded(response, [&] { RecordAnswer(request, response); });
  });
}

void ExperimentServer::Register(const httplib::Request& request, httplib::Response& response) {
  if (!http::RequireJsonRequest(request, response)) return;
  const json body = http::JsonBody(request);
  std::optional<std::string> id;
  const bool consented = body.contains("consent") && body["consent"] == true;
  if (options_.consent && !consented)
    return ReplyError(response, 400,
                      "registering needs the participant's consent (\"consent\": true)");
  if (body.contains("participant") && !body["participant"].is_null()) {
    const std::string text = body["participant"].get<std::string>();
    if (!text.empty()) id = text;
  }
  // Counted, and bounded, under one lock: a burst of registrations cannot overshoot the cap.
  const std::lock_guard<std::mutex> lock(registrations_mutex_);
  if (registrations_ >= options_.max_registrations)
    return ReplyError(response, 503,
                      "this server run takes no more participants (" +
                          std::to_string(options_.max_registrations) + " registered)");
  std::deque<std::chrono::steady_clock::time_point>& recent =
      recent_registrations_[request.remote_addr];
  const auto now = std::chrono::steady_clock::now();
  while (!recent.empty() && now - recent.front() >= std::chrono::minutes(1)) recent.pop_front();
  if (options_.registrations_per_minute > 0 &&
      int(recent.size()) >= options_.registrations_per_minute) {
    const auto wait =
        std::chrono::ceil<std::chrono::seconds>(recent.front() + std::chrono::minutes(1) - now);
    response.set_header("Retry-After", std::to_string(std::max<long long>(1, wait.count())));
    return ReplyError(response, 429,
                      "too many registrations from " + request.remote_addr + ": at most " +
                          std::to_string(options_.registrations_per_minute) + " a minute");
  }
  RegistrationDetails details{.consented = consented};
  if (body.contains("browser")) {
    if (!body["browser"].is_object()) throw std::invalid_argument("browser must be an object");
    details.browser = body["browser"].dump(-1, ' ', false, json::error_handler_t::replace);
    if (details.browser.size() > 2000) throw std::invalid_argument("browser: over 2000 bytes");
  }
  const Registration r = db_.Register(id, details);
  ++registrations_;
  recent.push_back(now);
  std::fprintf(stderr, "experiment: registered %s (group %s)\n", r.participant.id.c_str(),
               r.participant.group.c_str());
  http::ReplyJson(
      response,
      {{"participant", r.participant.id}, {"group", r.participant.group}, {"token", r.token}}, 201);
}

void ExperimentServer::ServeStimulus(const httplib::Request& request, httplib::Response& response) {
  const std::optional<Participant> p = Authenticate(request, response);
  if (!p) return;
  const int seq = std::stoi(request.matches[1]);
  const std::optional<TrialView> next =
      db_.Phase(p->id) == SessionPhase::kTrials ? db_.NextTrial(p->id) : std::nullopt;
  if (!next || next->seq != seq) {
    db_.Trial(p->id, seq);  // 404 if it is not theirs at all
    return ReplyError(response, 409, "trial " + std::to_string(seq) + " is not the current trial");
  }
  const fs::path file = manifest_.dir / next->stimulus.file;
  db_.CountPresentation(p->id, seq);
  response.set_header("Cache-Control", "no-store");
  response.set_content(json_fields::ReadText(file), http::ContentTypeOf(file));
}

void ExperimentServer::RecordAnswer(const httplib::Request& request, httplib::Response& response) {
  if (!http::RequireJsonRequest(request, response)) return;
  const std::optional<Participant> p = Authenticate(request, response);
  if (!p) return;
  const json body = json::parse(request.body);
  if (!body.contains("seq") || !body["seq"].is_number_integer())
    throw std::invalid_argument("seq (an integer) is required");
  Answer answer;
  if (body.contains("response") && !body["response"].is_null())
    answer.response = body["response"].get<std::string>();
  if (body.contains("rt_ms") && !body["rt_ms"].is_null()) {
    if (!body["rt_ms"].is_number()) throw std::invalid_argument("rt_ms must be a number");
    answer.rt_ms = static_cast<std::int64_t>(body["rt_ms"].get<double>() + 0.5);
  }
  const AnswerOutcome outcome = db_.RecordAnswer(p->id, body["seq"].get<int>(), answer);
  json reply = {{"outcome", outcome == AnswerOutcome::kRecorded ? "recorded" : "duplicate"},
                {"state", json::parse(StateJson(*p))}};
  http::ReplyJson(response, reply);
}

void ExperimentServer::ServeHeadphoneSound(const httplib::Request& request,
                                           httplib::Response& response) {
  const std::optional<Participant> p = Authenticate(request, response);
  if (!p) return;
  const int trial = std::stoi(request.matches[1]);
  const std::optional<HeadphoneTrialView> next = db_.NextHeadphoneTrial(p->id);
  if (!next || next->trial != trial)
    return ReplyError(response, 409,
                      "screening trial " + std::to_string(trial) + " is not the current one");
  response.set_header("Cache-Control", "no-store");
  response.set_content(headphone_sounds_.at({next->plan.quiet, next->plan.antiphase}), "audio/wav");
}

void ExperimentServer::RecordHeadphoneAnswer(const httplib::Request& request,
                                             httplib::Response& response) {
  if (!http::RequireJsonRequest(request, response)) return;
  const std::optional<Participant> p = Authenticate(request, response);
  if (!p) return;
  const json body = json::parse(request.body);
  if (!body.contains("trial") || !body["trial"].is_number_integer())
    throw std::invalid_argument("trial (an integer) is required");
  if (!body.contains("response") || !body["response"].is_number_integer())
    throw std::invalid_argument("response (1, 2 or 3) is required");
  const AnswerOutcome outcome =
      db_.RecordHeadphoneAnswer(p->id, body["trial"].get<int>(), body["response"].get<int>());
  if (outcome == AnswerOutcome::kRecorded && !db_.NextHeadphoneTrial(p->id))
    std::fprintf(stderr, "experiment: %s %s the headphone screening%s\n", p->id.c_str(),
                 db_.Headphones(p->id) == HeadphoneStatus::kPassed ? "passed" : "failed",
                 db_.Phase(p->id) == SessionPhase::kExcluded ? " (excluded)" : "");
  http::ReplyJson(response,
                  {{"outcome", outcome == AnswerOutcome::kRecorded ? "recorded" : "duplicate"},
                   {"state", json::parse(StateJson(*p))}});
}

void ExperimentServer::AddAdminRoutes() {
  http_->Get("/api/admin/status",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] {
                 if (!AuthenticateAdmin(request, response)) return;
                 json participants = json::array();
                 for (const Progress& p : db_.ListProgress())
                   participants.push_back(
                       {{"participant", p.participant},
                        {"group", p.group},
                        {"answered", p.answered},
                        {"trials", p.total},
                        {"registered_at", p.registered_at},
                        {"replayed", p.replayed},
                        {"headphones", HeadphoneStatusName(p.headphones)},
                        {"headphones_correct", p.headphones_correct},
                        {"browser", p.browser.empty() ? json(nullptr) : json::parse(p.browser)}});
                 response.set_header("Cache-Control", "no-store");
                 http::ReplyJson(response, {{"participants", participants}});
               });
             });
  http_->Get("/api/admin/answers.csv",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] {
                 if (!AuthenticateAdmin(request, response)) return;
                 response.set_header("Cache-Control", "no-store");
                 response.set_content(AnswersCsv(db_.Answers()), http::kCsvType);
               });
             });
}

}  // namespace avp::experiment
