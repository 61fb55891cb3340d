// avpuppet annotate: the labelling web page for a selection folder (annotate/annotation_server.h).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "avpuppet/annotate/annotation_server.h"
#include "avpuppet/cli/commands.h"

namespace avp::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnAnnotateSignal(int) { g_stop = true; }

struct AnnotateFlags {
  std::string selection;
  annotate::AnnotationServerOptions server;
};

int RunAnnotate(const AnnotateFlags& f) {
  annotate::AnnotationServer server(f.selection, f.server);
  const int port = server.Bind();
  // Tests read the port from this line: keep its shape.
  std::printf("annotate: serving %s at http://127.0.0.1:%d/ (Ctrl-C to stop)\n",
              f.selection.c_str(), port);
  std::fflush(stdout);

  // A signal handler may only set a flag; this thread turns it into a clean stop.
  std::signal(SIGINT, OnAnnotateSignal);
  std::signal(SIGTERM, OnAnnotateSignal);
  std::atomic<bool> served{false};
  std::thread watcher([&] {
    while (!g_stop && !served) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.Stop();
  });
  server.Serve();
  served = true;
  watcher.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  std::fprintf(stderr, "annotate: stopped; %s\n", server.Progress().c_str());
  return 0;
}

}  // namespace

Command RegisterAnnotate(CLI::App& app) {
  auto f = std::make_shared<AnnotateFlags>();
  CLI::App* c = app.add_subcommand(
      "annotate",
      "Label a selection folder in the browser (set the avatar's eyelids or tongue to match "
      "each crop; saves annotations.json), or correct a landmark review folder (drag the "
      "landmarks; saves landmark_corrections.json)");
  c->add_option("folder", f->selection,
                "Selection folder from 'avpuppet select-frames', or landmark review folder from "
                "'avpuppet select-landmark-frames'")
      ->required();
  c->add_option("--port", f->server.port, "Port on 127.0.0.1; 0 picks a free one")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  c->add_option("--backend", f->server.backend, "Renderer: auto (EGL, then OSMesa), egl, osmesa")
      ->check(CLI::IsMember({"auto", "egl", "osmesa"}))
      ->capture_default_str();
  return [f] { return RunAnnotate(*f); };
}

}  // namespace avp::cli
