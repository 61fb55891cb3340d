// avpuppet annotate: the labelling page for a selection folder, or the landmark correction page
// for a landmark review folder (annotate/annotation_server.h).
#include <cstdio>
#include <memory>
#include <string>

#include "avpuppet/annotate/annotation_server.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/serve_until_signal.h"

namespace avp::cli {
namespace {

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

  ServeUntilSignal([&] { server.Serve(); }, [&] { server.Stop(); });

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
