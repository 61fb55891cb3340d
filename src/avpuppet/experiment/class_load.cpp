#include "avpuppet/experiment/class_load.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <functional>
#include <latch>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

namespace avp::experiment {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// One participant's browser: one connection, kept alive, every request timed.
class Browser {
 public:
  Browser(const ClassLoadOptions& options, const std::atomic<bool>* stop)
      : http_(options.host, options.port), stop_(stop) {
    http_.set_keep_alive(true);
    http_.set_tcp_nodelay(true);  // as browsers do
    http_.set_connection_timeout(5);
    http_.set_read_timeout(30);
  }

  // The reply's JSON body if its status is `expected`; else nullopt, with the failure recorded
  // in `session` unless the run was stopped.
  std::optional<json> Request(ClassParticipant& session, const std::string& method,
                              const std::string& path, const json* body, int expected) {
    httplib::Headers headers;
    if (!session.token.empty()) headers.emplace("Authorization", "Bearer " + session.token);
    const auto start = Clock::now();
    const auto send = [&] {
      return method == "GET" ? http_.Get(path.c_str(), headers)
                             : http_.Post(path.c_str(), headers, body ? body->dump() : "{}",
                                          "application/json");
    };
    httplib::Result reply = send();
    // A kept-alive connection the server closed while this one was idle fails without a reply;
    // a browser then sends the request again on a new connection, and so does this one.
    if (!reply && reused_ && !(stop_ && *stop_)) reply = send();
    reused_ = static_cast<bool>(reply);
    latencies_ms_.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    if (reply && reply->status == expected) {
      if (method == "GET" && path.rfind("/api/stimulus/", 0) == 0) return json();
      return json::parse(reply->body, nullptr, false);
    }
    if (!(stop_ && *stop_) && session.error.empty())
      session.error = method + " " + path + ": " +
                      (reply ? std::to_string(reply->status) + " " + reply->body
                             : std::string("no reply (") + httplib::to_string(reply.error()) + ")");
    return std::nullopt;
  }

  std::vector<double>& latencies_ms() { return latencies_ms_; }
  // The last request's latency, taken out of latencies_ms().
  double TakeLast() {
    const double last = latencies_ms_.back();
    latencies_ms_.pop_back();
    return last;
  }

 private:
  httplib::Client http_;
  bool reused_ = false;  // the next request goes over a connection a reply came back on
  const std::atomic<bool>* stop_;
  std::vector<double> latencies_ms_;
};

// From a state to the end of the session, as the page goes: the stimulus, then the answer
// (the first choice). Returns the answers acknowledged.
long long Session(Browser& browser, ClassParticipant& session, json state, int think_ms,
                  const std::atomic<bool>* stop, std::atomic<long long>* acknowledged) {
  long long answers = 0;
  std::minstd_rand random(std::hash<std::string>{}(session.id));
  while (!(stop && *stop)) {
    if (state.value("done", false)) {
      session.done = true;
      break;
    }
    const int seq = state["trial"]["seq"];
    if (!browser.Request(session, "GET", "/api/stimulus/" + std::to_string(seq), nullptr, 200))
      break;
    if (think_ms > 0) {
      std::uniform_int_distribution<int> pause(think_ms / 2, think_ms + think_ms / 2);
      std::this_thread::sleep_for(std::chrono::milliseconds(pause(random)));
    }
    const json answer = {
        {"seq", seq}, {"response", state["trial"]["choices"][0]["consonant"]}, {"rt_ms", 500}};
    session.in_flight = seq;
    session.in_flight_answer = answer.dump();
    const std::optional<json> reply = browser.Request(session, "POST", "/api/answer", &answer, 200);
    if (!reply) break;
    session.acknowledged.push_back(seq);
    ++answers;
    if (acknowledged) ++*acknowledged;
    state = (*reply)["state"];
  }
  return answers;
}

// Runs `body(browser, session, index)` for each session on its own thread; collects the
// latencies.
template <typename Body>
ClassLoad RunAll(const ClassLoadOptions& options, std::vector<ClassParticipant> sessions,
                 const std::atomic<bool>* stop, Body body) {
  ClassLoad load;
  load.participants = std::move(sessions);
  std::mutex mutex;
  std::vector<std::thread> threads;
  const auto start = Clock::now();
  for (std::size_t i = 0; i < load.participants.size(); ++i)
    threads.emplace_back([&, i, stop] {
      Browser browser(options, stop);
      const long long answers = body(browser, load.participants[i], i);
      const std::lock_guard<std::mutex> lock(mutex);
      load.answers += answers;
      load.latencies_ms.insert(load.latencies_ms.end(), browser.latencies_ms().begin(),
                               browser.latencies_ms().end());
    });
  for (std::thread& t : threads) t.join();
  load.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return load;
}

}  // namespace

ClassLoad RunClass(const ClassLoadOptions& options, const std::atomic<bool>* stop,
                   std::atomic<long long>* acknowledged) {
  std::latch registered(options.participants);
  std::mutex mutex;
  std::vector<double> registration_ms;
  // When each participant opens the page, uniform over the arrival window, drawn up front from
  // one generator. (Seeding a minstd_rand with each index instead put every first draw within
  // the first 0.5 % of the window: all 200 registered in the same 20 ms.)
  std::vector<int> arrival_ms(std::size_t(options.participants), 0);
  std::mt19937 arrivals(20261220);
  std::uniform_int_distribution<int> arrival(0, std::max(0, options.arrival_ms));
  for (int& a : arrival_ms) a = arrival(arrivals);
  ClassLoad load = RunAll(
      options, std::vector<ClassParticipant>(std::size_t(options.participants)), stop,
      [&](Browser& browser, ClassParticipant& session, std::size_t index) -> long long {
        if (options.arrival_ms > 0)
          std::this_thread::sleep_for(std::chrono::milliseconds(arrival_ms[index]));
        const json none = json::object();
        const std::optional<json> reg =
            browser.Request(session, "POST", "/api/register", &none, 201);
        {
          const std::lock_guard<std::mutex> lock(mutex);
          registration_ms.push_back(browser.TakeLast());
        }
        if (reg) {
          session.id = (*reg)["participant"];
          session.token = (*reg)["token"];
        }
        if (options.arrival_ms == 0) registered.arrive_and_wait();
        if (!reg) return 0;
        const std::optional<json> state =
            browser.Request(session, "GET", "/api/state", nullptr, 200);
        return state ? Session(browser, session, *state, options.think_ms, stop, acknowledged) : 0;
      });
  load.registration_ms = std::move(registration_ms);
  return load;
}

ClassLoad ResumeClass(const ClassLoadOptions& options, std::vector<ClassParticipant> sessions) {
  return RunAll(
      options, std::move(sessions), nullptr,
      [&options](Browser& browser, ClassParticipant& session, std::size_t) -> long long {
        session.error.clear();
        std::optional<json> state = browser.Request(session, "GET", "/api/state", nullptr, 200);
        if (!state) return 0;
        long long answers = 0;
        // The answer whose reply was cut off: recorded now, or acknowledged as a
        // duplicate if it had been committed.
        const bool resend =
            session.in_flight >= 0 &&
            (session.acknowledged.empty() || session.acknowledged.back() != session.in_flight);
        if (resend) {
          const json answer = json::parse(session.in_flight_answer);
          state = browser.Request(session, "POST", "/api/answer", &answer, 200);
          if (!state) return 0;
          session.acknowledged.push_back(session.in_flight);
          ++answers;
          state = (*state)["state"];
        }
        return answers + Session(browser, session, *state, options.think_ms, nullptr, nullptr);
      });
}

}  // namespace avp::experiment
