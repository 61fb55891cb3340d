// What avpuppet's two local web servers (annotate, experiment serve) do alike on top of
// cpp-httplib: reply JSON and JSON errors, name content types, read JSON bodies, turn a
// handler's exceptions into replies, bind, and refuse requests that name a foreign Host on a
// loopback address.
//
// Thread safety: the functions keep no state; they may run on httplib's worker threads.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace httplib {
struct Request;
struct Response;
class Server;
}  // namespace httplib

namespace avp::http {

inline constexpr const char* kJsonType = "application/json";
inline constexpr const char* kHtmlType = "text/html; charset=utf-8";
inline constexpr const char* kCsvType = "text/csv; charset=utf-8";
inline constexpr const char* kPngType = "image/png";

// The content type for a served file by its extension (.png, .mp4/.m4v, .webm, .wav, .csv,
// .json, .html); application/octet-stream for anything else.
std::string ContentTypeOf(const std::filesystem::path& file);

// Sets the status and a JSON body.
void ReplyJson(httplib::Response& response, const nlohmann::json& body, int status = 200);
// Sets the status and {"error": message}.
void ReplyError(httplib::Response& response, int status, const std::string& message);
// The compiled-in page, never cached (a new binary serves a new page).
void ReplyPage(httplib::Response& response, std::string_view html);

// Whether the request says its body is JSON. Another web site open in the same browser may send
// simple (text/plain) POSTs to 127.0.0.1; a JSON content type needs a CORS preflight, which
// these servers never grant.
bool IsJsonRequest(const httplib::Request& request);
// Replies 415 with `message` and returns false unless IsJsonRequest.
bool RequireJsonRequest(const httplib::Request& request, httplib::Response& response,
                        const std::string& message = "send application/json");
// The body as JSON, {} for an empty body. Throws nlohmann::json::exception (Guarded: 400).
nlohmann::json JsonBody(const httplib::Request& request);

// A stage's own exception types -> a status (e.g. 404 for "not found"), 0 for the defaults.
using StatusOf = std::function<int(const std::exception&)>;
// Runs `handler`, turning what it throws into JSON error replies: std::invalid_argument 400, a
// JSON parse or type error 400 ("bad JSON: ..."), what `status_of` maps, anything else 500.
void Guarded(httplib::Response& response, const std::function<void()>& handler,
             const StatusOf& status_of = {});

struct ServerOptions {
  std::size_t max_body_bytes = 1 << 16;  // larger request bodies are refused (413)
  std::string log_name;                  // "annotate: GET /x: 404 ..." on stderr
  int log_from_status = 400;             // replies with this status or above are logged
  // Worker threads. A browser keeps its connection open between requests (keep-alive) and
  // cpp-httplib gives each open connection a worker while it lasts, so this is how many
  // clients are served at once; the others wait for a worker. 0: httplib's default (8 here).
  int workers = 0;
  // A kept-alive connection idle this long is closed, and its worker freed; it also ends after
  // this many requests (the browser opens another).
  int keep_alive_s = 5;
  int keep_alive_requests = 100;
};
// SO_REUSEADDR without httplib's SO_REUSEPORT (a quick restart works, a second server on the
// same port does not: it would take half the requests), the workers and keep-alive, the body
// limit and the error log.
void Configure(httplib::Server& server, const ServerOptions& options);
// Binds host:port (port 0: any free port) and returns the port. Throws std::runtime_error
// "cannot listen on HOST:PORT ...".
int Bind(httplib::Server& server, const std::string& host, int port);

// Serving a bound server on one thread and stopping it from another, in either order: httplib's
// stop() does nothing before the listen loop runs, and Serve may be between checking for a stop
// and starting it.
struct ServeState {
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> serving{false};
};
// Serves until StopServing (returns at once if it came first).
void Serve(httplib::Server& server, ServeState& state);
// Stops Serve, or makes it return at once if it has not started; from any thread.
void StopServing(httplib::Server& server, ServeState& state);

// 127.0.0.1, localhost or ::1.
bool IsLoopbackHost(std::string_view host);
// Refuses a request with more than one Host header (400), and (403) every request whose Host
// header is not 127.0.0.1:PORT, localhost:PORT or
// [::1]:PORT, PORT read from `port` at each request (it is known only after Bind): a web page
// that re-points its own domain at 127.0.0.1 (DNS rebinding) sends its own Host. `port` must
// outlive the server.
void RequireLoopbackHostHeader(httplib::Server& server, const std::atomic<int>& port);

}  // namespace avp::http
