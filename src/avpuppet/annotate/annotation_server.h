// `avpuppet annotate`: a local web server where a person labels a selection folder
// (appearance/selection_file.h). The page shows each selected crop beside the avatar, rendered
// by our renderer, with one slider per label - eyelid closure for eye items; tongue TB, TD, TTV,
// TTH for mouth items - and the annotator moves the avatar until it matches the crop, as the
// paper's annotators did. Saving writes annotations.json.
//
// Routes (127.0.0.1 only: the page writes files and has no authentication):
//   GET  /                  the page (annotation_page.html, compiled in)
//   GET  /api/selection     the items and their current labels (annotation_api.h)
//   GET  /crops/ID.png      an item's crop; nothing else of the folder is served
//   GET  /api/avatar.png?region=eye_l|eye_r|mouth&eyelid=E&tb=..&td=..&ttv=..&tth=..
//                           the avatar view for those values (avatar_view.h)
//   POST /api/labels        {ID: label, ...} merged into annotations.json (annotation_api.h);
//                           application/json only, so other sites' pages cannot post labels
//
// A landmark review folder (personal/landmark_review.h, from select-landmark-frames) gets the
// landmark correction page instead: each frame's face crop with the generic tracker's 68
// landmarks, which the person drags into place, accepts, or rejects the frame.
//   GET  /                  the page (landmark_page.html, compiled in)
//   GET  /api/review        the frames and their decisions (landmark_api.h)
//   GET  /frames/ID.png     a frame's face crop
//   POST /api/landmarks     {ID: decision, ...} merged into landmark_corrections.json
//                           (landmark_api.h); application/json only
// Errors are 4xx/5xx replies with a one-line JSON body {"error": "..."}.
//
// annotations.json (landmark_corrections.json) on disk is the truth: every request reads it, every
// save rewrites it whole (atomically, through appearance::WriteAnnotations), so the page always
// shows what a training run would read, even if the file was changed behind the server's back.
//
// Thread safety: Bind() and Serve() from one thread; Stop() from any thread (e.g. a signal
// watcher). Requests are served on httplib's worker threads; saves are serialised, avatar
// renders go through one render thread.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "avpuppet/annotate/avatar_view.h"
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/http/http_server.h"
#include "avpuppet/personal/landmark_review.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace avp::annotate {

struct AnnotationServerOptions {
  int port = 8765;               // TCP port on 127.0.0.1; 0 picks a free one
  std::string backend = "auto";  // renderer: "auto", "egl" or "osmesa"

  // Empty if the options are usable, else why not.
  std::string Check() const;
};

// What a folder holds: a selection to label (select-frames) or landmarks to review
// (select-landmark-frames).
enum class FolderKind { kSelection, kLandmarkReview };

class AnnotationServer {
 public:
  // Reads `dir`/selection.json and annotations.json (a missing annotations.json means no
  // labels yet), or `dir`/landmark_review.json and landmark_corrections.json. Throws
  // std::runtime_error with a one-line message for bad options, a folder with neither, or
  // labels that do not match their selection or review.
  AnnotationServer(std::filesystem::path dir, AnnotationServerOptions options);
  ~AnnotationServer();
  AnnotationServer(const AnnotationServer&) = delete;
  AnnotationServer& operator=(const AnnotationServer&) = delete;

  // Binds 127.0.0.1:options.port and returns the port bound (the chosen one for port 0). From
  // then on, requests must carry a loopback Host header naming that port (127.0.0.1:PORT,
  // localhost:PORT or [::1]:PORT), else 403, against DNS rebinding.
  // Throws std::runtime_error if the port cannot be bound (e.g. in use).
  int Bind();
  // Serves requests until Stop(). Requires Bind().
  void Serve();
  // Makes Serve() return (at once if it has not started yet). Safe from any thread, once or
  // more; not from a signal handler.
  void Stop();

  FolderKind kind() const { return kind_; }
  const appearance::Selection& selection() const { return selection_; }
  // What annotations.json holds now (a selection folder).
  appearance::Annotations ReadCurrentAnnotations() const;
  // What landmark_corrections.json holds now (a landmark review folder).
  personal::LandmarkCorrections ReadCurrentCorrections() const;
  // One line on the work done so far: "2 of 4 items labelled by a person", or
  // "3 of 40 frames reviewed (1 corrected, 1 accepted, 1 rejected)".
  std::string Progress() const;

 private:
  void AddRoutes();
  void AddSelectionRoutes();
  void AddReviewRoutes();
  void ServeFrame(const httplib::Request& request, httplib::Response& response) const;
  void SaveLandmarks(const httplib::Request& request, httplib::Response& response);
  void ServeCrop(const httplib::Request& request, httplib::Response& response) const;
  void ServeAvatar(const httplib::Request& request, httplib::Response& response);
  void SaveLabels(const httplib::Request& request, httplib::Response& response);

  const std::filesystem::path dir_;
  const AnnotationServerOptions options_;
  FolderKind kind_ = FolderKind::kSelection;
  appearance::Selection selection_;
  personal::LandmarkReview review_;
  std::unique_ptr<httplib::Server> http_;
  AvatarViewRenderer renderer_;
  mutable std::mutex save_mutex_;  // one read-merge-write of the labels file at a time
  http::ServeState serve_state_;
  std::atomic<int> port_{0};  // the port bound: requests must name 127.0.0.1:port_ as Host
};

}  // namespace avp::annotate
