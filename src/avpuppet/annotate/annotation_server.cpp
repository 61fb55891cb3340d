#include "avpuppet/annotate/annotation_server.h"

#include <httplib.h>
#include <sys/socket.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "avpuppet/annotate/annotation_api.h"
#include "avpuppet/annotate/annotation_page.h"
#include "avpuppet/annotate/landmark_api.h"
#include "avpuppet/core/json_fields.h"
#include "avpuppet/core/paths.h"

namespace avp::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kHost = "127.0.0.1";

void ReplyError(httplib::Response& response, int status, const std::string& message) {
  response.status = status;
  response.set_content(json{{"error", message}}.dump(), "application/json");
}

// Runs a handler, turning its exceptions into replies: std::invalid_argument is the client's
// mistake (400), anything else ours or the disk's (500).
template <typename Handler>
void Guarded(httplib::Response& response, Handler handler) {
  try {
    handler();
  } catch (const std::invalid_argument& e) {
    ReplyError(response, 400, e.what());
  } catch (const std::exception& e) {
    ReplyError(response, 500, e.what());
  }
}

// A query parameter as a number in [lo, hi]; `fallback` when absent.
double QueryNumber(const httplib::Request& request, const char* key, double lo, double hi,
                   double fallback) {
  if (!request.has_param(key)) return fallback;
  const std::string text = request.get_param_value(key);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(value >= lo && value <= hi)) {
    std::ostringstream message;
    message << key << " must be a number in " << lo << ".." << hi << ", not '" << text.substr(0, 40)
            << "'";
    throw std::invalid_argument(message.str());
  }
  return value;
}

AvatarView ParseAvatarQuery(const httplib::Request& request) {
  if (!request.has_param("region"))
    throw std::invalid_argument("region is required (eye_l, eye_r or mouth)");
  AvatarView view;
  view.region = appearance::ParseRegion(request.get_param_value("region"));
  view.eyelid = QueryNumber(request, "eyelid", 0.0, 1.0, 0.0);
  const char* keys[] = {"tb", "td", "ttv", "tth"};
  const double limit = appearance::kTongueLabelLimit;
  for (std::size_t k = 0; k < view.tongue.size(); ++k)
    view.tongue[k] = QueryNumber(request, keys[k], -limit, limit, 0.0);
  return view;
}

}  // namespace

std::string AnnotationServerOptions::Check() const {
  if (port < 0 || port > 65535) return "port must be in 0..65535, not " + std::to_string(port);
  if (backend != "auto" && backend != "egl" && backend != "osmesa")
    return "backend must be auto, egl or osmesa, not '" + backend + "'";
  return "";
}

AnnotationServer::AnnotationServer(fs::path dir, AnnotationServerOptions options)
    : dir_(std::move(dir)),
      options_(std::move(options)),
      http_(std::make_unique<httplib::Server>()),
      renderer_(options_.backend) {
  if (const std::string error = options_.Check(); !error.empty()) throw std::runtime_error(error);
  if (fs::is_regular_file(dir_ / "landmark_review.json")) {
    kind_ = FolderKind::kLandmarkReview;
    review_ = personal::ReadLandmarkReview(dir_);
    ReadCurrentCorrections();  // throws if they belong to another review or are malformed
  } else if (fs::is_regular_file(dir_ / "selection.json")) {
    selection_ = appearance::ReadSelection(dir_);
    ReadCurrentAnnotations();  // throws if they belong to another selection or are malformed
  } else {
    throw std::runtime_error(dir_.string() +
                             ": no selection.json here (make one with avpuppet select-frames) "
                             "and no landmark_review.json (avpuppet select-landmark-frames)");
  }
  AddRoutes();
}

AnnotationServer::~AnnotationServer() { Stop(); }

appearance::Annotations AnnotationServer::ReadCurrentAnnotations() const {
  if (!fs::exists(dir_ / "annotations.json")) return appearance::Annotations{selection_.digest, {}};
  return appearance::ReadAnnotations(dir_, selection_);
}

personal::LandmarkCorrections AnnotationServer::ReadCurrentCorrections() const {
  return personal::ReadLandmarkCorrections(dir_, review_);
}

std::string AnnotationServer::Progress() const {
  if (kind_ == FolderKind::kLandmarkReview)
    return ReviewProgress(review_, ReadCurrentCorrections());
  return std::to_string(PersonLabelCount(ReadCurrentAnnotations())) + " of " +
         std::to_string(selection_.items.size()) + " items labelled by a person";
}

int AnnotationServer::Bind() {
  const std::string where = std::string(kHost) + ":" + std::to_string(options_.port);
  if (options_.port == 0) {
    const int port = http_->bind_to_any_port(kHost);
    if (port <= 0) throw std::runtime_error("cannot listen on " + where);
    return port;
  }
  if (!http_->bind_to_port(kHost, options_.port))
    throw std::runtime_error("cannot listen on " + where + " (in use? --port 0 picks a free port)");
  return options_.port;
}

void AnnotationServer::Serve() {
  serving_ = true;
  if (!stop_requested_) http_->listen_after_bind();
  serving_ = false;
}

void AnnotationServer::Stop() {
  stop_requested_ = true;
  // httplib's stop() does nothing before the listen loop runs; Serve() may be between checking
  // stop_requested_ and starting it. Wait for one or the other.
  while (serving_ && !http_->is_running())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  http_->stop();
}

void AnnotationServer::AddRoutes() {
  // httplib's default also sets SO_REUSEPORT, which would let a second `annotate` share the
  // port and half the requests; SO_REUSEADDR alone still allows a quick restart.
  http_->set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  http_->set_payload_max_length(1 << 20);  // a save is a few hundred bytes
  // Log only what went wrong: the annotator watches the page, not the terminal.
  http_->set_logger([](const httplib::Request& request, const httplib::Response& response) {
    if (response.status >= 400)
      std::fprintf(stderr, "annotate: %s %s: %d %s\n", request.method.c_str(), request.path.c_str(),
                   response.status, response.body.substr(0, 200).c_str());
  });

  if (kind_ == FolderKind::kLandmarkReview)
    AddReviewRoutes();
  else
    AddSelectionRoutes();
}

void AnnotationServer::AddReviewRoutes() {
  http_->Get("/", [](const httplib::Request&, httplib::Response& response) {
    const std::string_view page = LandmarkPage();
    response.set_content(page.data(), page.size(), "text/html; charset=utf-8");
  });
  http_->Get("/api/review", [this](const httplib::Request&, httplib::Response& response) {
    Guarded(response, [&] {
      response.set_header("Cache-Control", "no-store");
      response.set_content(ReviewJson(review_, ReadCurrentCorrections(), dir_.string()),
                           "application/json");
    });
  });
  http_->Get(R"(/frames/([^/]+)\.png)",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] { ServeFrame(request, response); });
             });
  http_->Post("/api/landmarks",
              [this](const httplib::Request& request, httplib::Response& response) {
                Guarded(response, [&] { SaveLandmarks(request, response); });
              });
}

void AnnotationServer::AddSelectionRoutes() {
  http_->Get("/", [](const httplib::Request&, httplib::Response& response) {
    const std::string_view page = AnnotationPage();
    response.set_content(page.data(), page.size(), "text/html; charset=utf-8");
  });
  http_->Get("/api/selection", [this](const httplib::Request&, httplib::Response& response) {
    Guarded(response, [&] {
      response.set_header("Cache-Control", "no-store");
      response.set_content(SelectionJson(selection_, ReadCurrentAnnotations(), dir_.string()),
                           "application/json");
    });
  });
  http_->Get(R"(/crops/([^/]+)\.png)",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] { ServeCrop(request, response); });
             });
  http_->Get("/api/avatar.png",
             [this](const httplib::Request& request, httplib::Response& response) {
               Guarded(response, [&] { ServeAvatar(request, response); });
             });
  http_->Post("/api/labels", [this](const httplib::Request& request, httplib::Response& response) {
    Guarded(response, [&] { SaveLabels(request, response); });
  });
}

void AnnotationServer::ServeCrop(const httplib::Request& request,
                                 httplib::Response& response) const {
  // The id is looked up, never used as a path: only the selection's own crops are served.
  const std::string id = request.matches[1];
  const appearance::SelectionItem* item = selection_.Find(id);
  if (item == nullptr || !StaysInsideFolder(item->crop) || !fs::is_regular_file(dir_ / item->crop))
    return ReplyError(response, 404, "no crop for item '" + id.substr(0, 40) + "'");
  response.set_content(json_fields::ReadText(dir_ / item->crop), "image/png");
}

void AnnotationServer::ServeFrame(const httplib::Request& request,
                                  httplib::Response& response) const {
  const std::string id = request.matches[1];
  const personal::ReviewItem* item = review_.Find(id);
  if (item == nullptr || !fs::is_regular_file(dir_ / item->image))
    return ReplyError(response, 404, "no frame for item '" + id.substr(0, 40) + "'");
  response.set_content(json_fields::ReadText(dir_ / item->image), "image/png");
}

void AnnotationServer::SaveLandmarks(const httplib::Request& request, httplib::Response& response) {
  if (request.get_header_value("Content-Type").rfind("application/json", 0) != 0)
    return ReplyError(response, 415, "landmarks must be sent as application/json");
  std::lock_guard lock(save_mutex_);
  personal::LandmarkCorrections corrections = ReadCurrentCorrections();
  const std::vector<std::string> ids = ApplyLandmarkUpdates(review_, request.body, &corrections);
  personal::WriteLandmarkCorrections(dir_, review_, corrections);
  // Reply with what the file now says.
  const personal::LandmarkCorrections saved = ReadCurrentCorrections();
  json reply;
  reply["saved"] = ids;
  json decisions = json::object();
  for (const std::string& id : ids) {
    const auto it = saved.items.find(id);
    decisions[id] =
        it == saved.items.end() ? json(nullptr) : json(personal::DecisionName(it->second.decision));
  }
  reply["decisions"] = decisions;
  reply["reviewed"] = saved.items.size();
  reply["total"] = review_.items.size();
  response.set_content(reply.dump(), "application/json");
}

void AnnotationServer::ServeAvatar(const httplib::Request& request, httplib::Response& response) {
  const AvatarView view = ParseAvatarQuery(request);
  const std::string png = EncodePng(renderer_.Render(view));
  // The same query always gives the same picture: let the browser keep it while the slider
  // passes the same values again.
  response.set_header("Cache-Control", "private, max-age=600");
  response.set_content(png, "image/png");
}

void AnnotationServer::SaveLabels(const httplib::Request& request, httplib::Response& response) {
  // Another web site open in the same browser may send simple (text/plain) POSTs to 127.0.0.1;
  // a JSON content type needs a CORS preflight, which this server never grants.
  if (request.get_header_value("Content-Type").rfind("application/json", 0) != 0)
    return ReplyError(response, 415, "labels must be sent as application/json");
  std::lock_guard lock(save_mutex_);
  appearance::Annotations annotations = ReadCurrentAnnotations();
  const std::vector<std::string> ids = ApplyLabelUpdates(selection_, request.body, &annotations);
  appearance::WriteAnnotations(dir_, selection_, annotations);
  // Reply with what the file now says, not with what was sent.
  const appearance::Annotations saved = ReadCurrentAnnotations();
  json reply;
  reply["saved"] = ids;
  reply["labels"] = json::parse(LabelsJson(saved, ids));
  reply["labelled"] = PersonLabelCount(saved);
  reply["total"] = selection_.items.size();
  response.set_content(reply.dump(), "application/json");
}

}  // namespace avp::annotate
