#include "avpuppet/experiment/experiment_server.h"

#include <httplib.h>
#include <sys/socket.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>
#include <utility>

#include "avpuppet/experiment/answers_csv.h"
#include "avpuppet/experiment/experiment_page.h"

namespace avp::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void ReplyError(httplib::Response& response, int status, const std::string& message) {
  response.status = status;
  response.set_content(json{{"error", message}}.dump(), "application/json");
}

// Exceptions to replies: the client's mistakes are 4xx, anything else 500.
template <typename Handler>
void Guarded(httplib::Response& response, Handler handler) {
  try {
    handler();
  } catch (const std::invalid_argument& e) {
    ReplyError(response, 400, e.what());
  } catch (const json::exception& e) {
    ReplyError(response, 400, std::string("bad JSON: ") + e.what());
  } catch (const NotFound& e) {
    ReplyError(response, 404, e.what());
  } catch (const Conflict& e) {
    ReplyError(response, 409, e.what());
  } catch (const std::exception& e) {
    ReplyError(response, 500, e.what());
  }
}

bool IsJson(const httplib::Request& request) {
  return request.get_header_value("Content-Type").rfind("application/json", 0) == 0;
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

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string ContentType(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".mp4" || ext == ".m4v") return "video/mp4";
  if (ext == ".webm") return "video/webm";
  if (ext == ".wav") return "audio/wav";
  return "application/octet-stream";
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

}  // namespace

std::string ExperimentServerOptions::Check() const {
  if (port < 0 || port > 65535) return "port must be in 0..65535, not " + std::to_string(port);
  if (admin_token.size() < 16) return "the admin token must have at least 16 characters";
  if (host.empty()) return "no host to listen on";
  return "";
}

ExperimentServer::ExperimentServer(Manifest manifest, ExperimentDb db,
                                   ExperimentServerOptions options)
    : manifest_(std::move(manifest)),
      db_(std::move(db)),
      options_(std::move(options)),
      http_(std::make_unique<httplib::Server>()) {
  if (const std::string error = options_.Check(); !error.empty()) throw std::runtime_error(error);
  AddRoutes();
}

ExperimentServer::~ExperimentServer() { Stop(); }

int ExperimentServer::Bind() {
  const std::string where = options_.host + ":" + std::to_string(options_.port);
  if (options_.port == 0) {
    const int port = http_->bind_to_any_port(options_.host);
    if (port <= 0) throw std::runtime_error("cannot listen on " + where);
    return port_ = port;
  }
  if (!http_->bind_to_port(options_.host, options_.port))
    throw std::runtime_error("cannot listen on " + where + " (in use? --port 0 picks a free port)");
  return port_ = options_.port;
}

void ExperimentServer::Serve() {
  serving_ = true;
  if (!stop_requested_) http_->listen_after_bind();
  serving_ = false;
}

void ExperimentServer::Stop() {
  stop_requested_ = true;
  while (serving_ && !http_->is_running())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  http_->stop();
}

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
  const std::optional<TrialView> next = db_.NextTrial(participant.id);
  json state = {{"participant", participant.id},
                {"group", participant.group},
                {"time_limit_ms", db_.design().time_limit_ms},
                {"done", !next.has_value()}};
  if (next) state["trial"] = TrialJson(*next);
  return state.dump();
}

void ExperimentServer::AddRoutes() {
  // SO_REUSEADDR without httplib's SO_REUSEPORT: a quick restart works, a second server on the
  // same port does not (it would take half the requests).
  http_->set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  http_->set_payload_max_length(1 << 16);
  const bool loopback =
      options_.host == "127.0.0.1" || options_.host == "localhost" || options_.host == "::1";
  if (loopback)
    http_->set_pre_routing_handler(
        [this](const httplib::Request& request, httplib::Response& response) {
          const std::string host = request.get_header_value("Host");
          const std::string port = ":" + std::to_string(port_.load());
          if (host == "127.0.0.1" + port || host == "localhost" + port || host == "[::1]" + port)
            return httplib::Server::HandlerResponse::Unhandled;
          ReplyError(response, 403, "unexpected Host header '" + host.substr(0, 60) + "'");
          return httplib::Server::HandlerResponse::Handled;
        });
  http_->set_logger([](const httplib::Request& request, const httplib::Response& response) {
    if (response.status >= 500)
      std::fprintf(stderr, "experiment: %s %s: %d %s\n", request.method.c_str(),
                   request.path.c_str(), response.status, response.body.substr(0, 200).c_str());
  });

  http_->Get("/", [](const httplib::Request&, httplib::Response& response) {
    const std::string_view page = ExperimentPage();
    response.set_header("Cache-Control", "no-store");
    response.set_content(page.data(), page.size(), "text/html; charset=utf-8");
  });

  http_->Post(
      "/api/register", [this](const httplib::Request& request, httplib::Response& response) {
        Guarded(response, [&] {
          if (!IsJson(request)) return ReplyError(response, 415, "send application/json");
          const json body = request.body.empty() ? json::object() : json::parse(request.body);
          std::optional<std::string> id;
          if (body.contains("participant") && !body["participant"].is_null()) {
            const std::string text = body["participant"].get<std::string>();
            if (!text.empty()) id = text;
          }
          const Registration r = db_.Register(id);
          std::fprintf(stderr, "experiment: registered %s (group %s)\n", r.participant.id.c_str(),
                       r.participant.group.c_str());
          response.status = 201;
          response.set_content(json{{"participant", r.participant.id},
                                    {"group", r.participant.group},
                                    {"token", r.token}}
                                   .dump(),
                               "application/json");
        });
      });

  http_->Get("/api/state", [this](const httplib::Request& request, httplib::Response& response) {
    Guarded(response, [&] {
      const std::optional<Participant> p = Authenticate(request, response);
      if (!p) return;
      response.set_header("Cache-Control", "no-store");
      response.set_content(StateJson(*p), "application/json");
    });
  });

  http_->Get(R"(/api/stimulus/(\d{1,9}))",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] {
                 const std::optional<Participant> p = Authenticate(request, response);
                 if (!p) return;
                 const int seq = std::stoi(request.matches[1]);
                 const std::optional<TrialView> next = db_.NextTrial(p->id);
                 if (!next || next->seq != seq) {
                   db_.Trial(p->id, seq);  // 404 if it is not theirs at all
                   return ReplyError(response, 409,
                                     "trial " + std::to_string(seq) + " is not the current trial");
                 }
                 const fs::path file = manifest_.dir / next->stimulus.file;
                 db_.CountPresentation(p->id, seq);
                 response.set_header("Cache-Control", "no-store");
                 response.set_content(ReadWholeFile(file), ContentType(file));
               });
             });

  http_->Post("/api/answer", [this](const httplib::Request& request, httplib::Response& response) {
    Guarded(response, [&] {
      if (!IsJson(request)) return ReplyError(response, 415, "send application/json");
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
      response.set_content(reply.dump(), "application/json");
    });
  });

  http_->Get(
      "/api/admin/status", [this](const httplib::Request& request, httplib::Response& response) {
        Guarded(response, [&] {
          if (!AuthenticateAdmin(request, response)) return;
          json participants = json::array();
          for (const Progress& p : db_.ListProgress())
            participants.push_back({{"participant", p.participant},
                                    {"group", p.group},
                                    {"answered", p.answered},
                                    {"trials", p.total},
                                    {"registered_at", p.registered_at},
                                    {"replayed", p.replayed}});
          response.set_header("Cache-Control", "no-store");
          response.set_content(json{{"participants", participants}}.dump(), "application/json");
        });
      });

  http_->Get("/api/admin/answers.csv",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] {
                 if (!AuthenticateAdmin(request, response)) return;
                 response.set_header("Cache-Control", "no-store");
                 response.set_content(AnswersCsv(db_.Answers()), "text/csv; charset=utf-8");
               });
             });
}

}  // namespace avp::experiment
