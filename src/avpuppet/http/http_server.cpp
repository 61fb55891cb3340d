#include "avpuppet/http/http_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace avp::http {

namespace {

// The socket bind_to_port last made on this thread: Configure's socket-options callback runs
// inside it, on the binding thread, for each socket it tries.
thread_local int t_bound_socket = -1;

// cpp-httplib listens with a backlog of 5 (compiled into Debian's library): a class whose
// browsers connect at once would overflow it, and Linux then drops their handshakes, which the
// clients see as one to three seconds of latency or a connection reset. Listening again on the
// bound socket raises the backlog to the system's maximum.
void RaiseListenBacklog() {
  if (t_bound_socket >= 0) ::listen(t_bound_socket, SOMAXCONN);
  t_bound_socket = -1;
}

}  // namespace

std::string ContentTypeOf(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".png") return kPngType;
  if (ext == ".mp4" || ext == ".m4v") return "video/mp4";
  if (ext == ".webm") return "video/webm";
  if (ext == ".wav") return "audio/wav";
  if (ext == ".csv") return kCsvType;
  if (ext == ".json") return kJsonType;
  if (ext == ".html") return kHtmlType;
  return "application/octet-stream";
}

void ReplyJson(httplib::Response& response, const nlohmann::json& body, int status) {
  response.status = status;
  // Invalid UTF-8 (a client's bytes echoed in an error message) is replaced, not a throw that
  // would turn the reply into an empty 500.
  response.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                       kJsonType);
}

void ReplyError(httplib::Response& response, int status, const std::string& message) {
  ReplyJson(response, nlohmann::json{{"error", message}}, status);
}

void ReplyPage(httplib::Response& response, std::string_view html) {
  response.set_header("Cache-Control", "no-store");
  response.set_content(html.data(), html.size(), kHtmlType);
}

bool IsJsonRequest(const httplib::Request& request) {
  return request.get_header_value("Content-Type").rfind(kJsonType, 0) == 0;
}

bool RequireJsonRequest(const httplib::Request& request, httplib::Response& response,
                        const std::string& message) {
  if (IsJsonRequest(request)) return true;
  ReplyError(response, 415, message);
  return false;
}

nlohmann::json JsonBody(const httplib::Request& request) {
  return request.body.empty() ? nlohmann::json::object() : nlohmann::json::parse(request.body);
}

void Guarded(httplib::Response& response, const std::function<void()>& handler,
             const StatusOf& status_of) {
  try {
    handler();
  } catch (const std::invalid_argument& e) {
    ReplyError(response, 400, e.what());
  } catch (const nlohmann::json::exception& e) {
    ReplyError(response, 400, std::string("bad JSON: ") + e.what());
  } catch (const std::exception& e) {
    const int status = status_of ? status_of(e) : 0;
    ReplyError(response, status != 0 ? status : 500, e.what());
  }
}

void Configure(httplib::Server& server, const ServerOptions& options) {
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    t_bound_socket = sock;
  });
  // Replies go out whole at once: without it, Nagle's algorithm holds a reply's second write
  // until the client's delayed acknowledgement, 40 ms later.
  server.set_tcp_nodelay(true);
  server.set_payload_max_length(options.max_body_bytes);
  if (options.workers > 0)
    server.new_task_queue = [n = std::size_t(options.workers)] {
      return new httplib::ThreadPool(n);
    };
  server.set_keep_alive_timeout(options.keep_alive_s);
  server.set_keep_alive_max_count(std::size_t(options.keep_alive_requests));
  server.set_logger([options](const httplib::Request& request, const httplib::Response& response) {
    if (response.status >= options.log_from_status)
      std::fprintf(stderr, "%s: %s %s: %d %s\n", options.log_name.c_str(), request.method.c_str(),
                   request.path.c_str(), response.status, response.body.substr(0, 200).c_str());
  });
}

int Bind(httplib::Server& server, const std::string& host, int port) {
  const std::string where = host + ":" + std::to_string(port);
  t_bound_socket = -1;
  if (port == 0) {
    const int chosen = server.bind_to_any_port(host);
    if (chosen <= 0) throw std::runtime_error("cannot listen on " + where);
    RaiseListenBacklog();
    return chosen;
  }
  if (!server.bind_to_port(host, port))
    throw std::runtime_error("cannot listen on " + where + " (in use? --port 0 picks a free port)");
  RaiseListenBacklog();
  return port;
}

void Serve(httplib::Server& server, ServeState& state) {
  state.serving = true;
  if (!state.stop_requested) server.listen_after_bind();
  state.serving = false;
}

void StopServing(httplib::Server& server, ServeState& state) {
  state.stop_requested = true;
  // Wait for Serve to start its loop or to give up.
  while (state.serving && !server.is_running())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  server.stop();
}

bool IsLoopbackHost(std::string_view host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

void RequireLoopbackHostHeader(httplib::Server& server, const std::atomic<int>& port) {
  server.set_pre_routing_handler([&port](const httplib::Request& request,
                                         httplib::Response& response) {
    // Two Host headers: which one a proxy or cache in between read is anyone's guess.
    if (request.get_header_value_count("Host") != 1) {
      ReplyError(response, 400, "a request names exactly one Host");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string host = request.get_header_value("Host");
    const std::string suffix = ":" + std::to_string(port.load());
    if (host == "127.0.0.1" + suffix || host == "localhost" + suffix || host == "[::1]" + suffix)
      return httplib::Server::HandlerResponse::Unhandled;
    ReplyError(response, 403, "unexpected Host header '" + host.substr(0, 60) + "'");
    return httplib::Server::HandlerResponse::Handled;
  });
}

}  // namespace avp::http
