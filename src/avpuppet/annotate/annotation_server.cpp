#include "avpuppet/annotate/annotation_server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "avpuppet/annotate/annotation_api.h"
#include "avpuppet/annotate/annotation_page.h"
#include "avpuppet/annotate/landmark_api.h"
#include "avpuppet/core/json_fields.h"
#include "avpuppet/core/paths.h"
#include "avpuppet/http/http_server.h"

namespace avp::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kHost = "127.0.0.1";

using http::Guarded;
using http::ReplyError;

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
  // The query keys are the channels' names without it: tb, td, ttv, tth.
  constexpr std::string_view kTonguePrefix = "tongue_";
  const double limit = appearance::kTongueLabelLimit;
  for (const auto& [member, name] : TongueShape::kChannels)
    view.tongue.*member = QueryNumber(request, name + kTonguePrefix.size(), -limit, limit, 0.0);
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

int AnnotationServer::Bind() { return port_ = http::Bind(*http_, kHost, options_.port); }

void AnnotationServer::Serve() { http::Serve(*http_, serve_state_); }

void AnnotationServer::Stop() { http::StopServing(*http_, serve_state_); }

void AnnotationServer::AddRoutes() {
  // A save is a few hundred bytes. Log only what went wrong: the annotator watches the page,
  // not the terminal.
  http::Configure(*http_,
                  {.max_body_bytes = 1 << 20, .log_name = "annotate", .log_from_status = 400});
  http::RequireLoopbackHostHeader(*http_, port_);

  if (kind_ == FolderKind::kLandmarkReview)
    AddReviewRoutes();
  else
    AddSelectionRoutes();
}

void AnnotationServer::AddReviewRoutes() {
  http_->Get("/", [](const httplib::Request&, httplib::Response& response) {
    http::ReplyPage(response, LandmarkPage());
  });
  http_->Get("/api/review", [this](const httplib::Request&, httplib::Response& response) {
    Guarded(response, [&] {
      response.set_header("Cache-Control", "no-store");
      response.set_content(ReviewJson(review_, ReadCurrentCorrections(), dir_.string()),
                           http::kJsonType);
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
    http::ReplyPage(response, AnnotationPage());
  });
  http_->Get("/api/selection", [this](const httplib::Request&, httplib::Response& response) {
    Guarded(response, [&] {
      response.set_header("Cache-Control", "no-store");
      response.set_content(SelectionJson(selection_, ReadCurrentAnnotations(), dir_.string()),
                           http::kJsonType);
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
  response.set_content(json_fields::ReadText(dir_ / item->crop), http::kPngType);
}

void AnnotationServer::ServeFrame(const httplib::Request& request,
                                  httplib::Response& response) const {
  const std::string id = request.matches[1];
  const personal::ReviewItem* item = review_.Find(id);
  if (item == nullptr || !fs::is_regular_file(dir_ / item->image))
    return ReplyError(response, 404, "no frame for item '" + id.substr(0, 40) + "'");
  response.set_content(json_fields::ReadText(dir_ / item->image), http::kPngType);
}

void AnnotationServer::SaveLandmarks(const httplib::Request& request, httplib::Response& response) {
  if (!http::RequireJsonRequest(request, response, "landmarks must be sent as application/json"))
    return;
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
  http::ReplyJson(response, reply);
}

void AnnotationServer::ServeAvatar(const httplib::Request& request, httplib::Response& response) {
  const AvatarView view = ParseAvatarQuery(request);
  const std::string png = EncodePng(renderer_.Render(view));
  // The same query always gives the same picture: let the browser keep it while the slider
  // passes the same values again.
  response.set_header("Cache-Control", "private, max-age=600");
  response.set_content(png, http::kPngType);
}

void AnnotationServer::SaveLabels(const httplib::Request& request, httplib::Response& response) {
  if (!http::RequireJsonRequest(request, response, "labels must be sent as application/json"))
    return;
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
  http::ReplyJson(response, reply);
}

}  // namespace avp::annotate
