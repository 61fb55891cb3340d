#include "avpuppet/core/temporaries.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace avp {

namespace {

// The record: a list of slots that only grows, each holding a path or null. A handler walks it
// without a lock, so a path's text is never changed or freed while the process runs: a slot
// given up is set to null and may later point to another path, and every path ever recorded
// stays in `g_texts` (a few hundred bytes per output written).
struct Slot {
  std::atomic<const char*> path{nullptr};
  Slot* next = nullptr;
};

std::atomic<Slot*> g_slots{nullptr};
std::mutex g_mutex;  // writers only; guards the two below and the slots' reuse
std::vector<std::unique_ptr<Slot>> g_owned_slots;
std::vector<std::unique_ptr<char[]>> g_texts;

std::atomic<int> g_children[64];

bool SameText(const char* a, const char* b) { return std::strcmp(a, b) == 0; }

bool IsDotOrDotDot(const char* name) {
  return name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'));
}

// Removes `name` in the folder `dir`: a file, or a folder with everything in it (to a depth
// that no output of ours reaches). Only system calls: safe in a signal handler.
void RemoveAt(int dir, const char* name, int depth) {
  if (::unlinkat(dir, name, 0) == 0 || errno == ENOENT || depth > 16) return;
  const int folder = ::openat(dir, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (folder < 0) return;
  // Removing entries while reading the folder may skip some: read it again until it is empty.
  for (int pass = 0; pass < 8; ++pass) {
    alignas(alignof(struct dirent64)) char buffer[2048];
    bool removed = false;
    ::lseek(folder, 0, SEEK_SET);
    for (;;) {
      const ssize_t bytes = ::getdents64(folder, buffer, sizeof buffer);
      if (bytes <= 0) break;
      for (ssize_t offset = 0; offset < bytes;) {
        const auto* entry = reinterpret_cast<const struct dirent64*>(buffer + offset);
        offset += entry->d_reclen;
        if (IsDotOrDotDot(entry->d_name)) continue;
        RemoveAt(folder, entry->d_name, depth + 1);
        removed = true;
      }
    }
    if (!removed) break;
  }
  ::close(folder);
  ::unlinkat(dir, name, AT_REMOVEDIR);
}

constexpr int kEndingSignals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGPIPE, SIGALRM,   SIGTERM,
                                  SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF,
                                  SIGABRT, SIGBUS,  SIGFPE,  SIGILL,  SIGSEGV};

extern "C" void OnEndingSignal(int signal) { EndWithSignal(signal); }

}  // namespace

void RegisterTemporary(const std::filesystem::path& path) {
  const std::string& text = path.native();
  if (text.empty() || text.size() >= PATH_MAX) return;
  auto copy = std::make_unique<char[]>(text.size() + 1);
  std::memcpy(copy.get(), text.c_str(), text.size() + 1);
  const std::lock_guard<std::mutex> lock(g_mutex);
  Slot* free_slot = nullptr;
  for (Slot* s = g_slots.load(std::memory_order_acquire); s && !free_slot; s = s->next)
    if (!s->path.load(std::memory_order_relaxed)) free_slot = s;
  if (!free_slot) {
    g_owned_slots.push_back(std::make_unique<Slot>());
    free_slot = g_owned_slots.back().get();
    free_slot->next = g_slots.load(std::memory_order_relaxed);
    g_slots.store(free_slot, std::memory_order_release);
  }
  free_slot->path.store(copy.get(), std::memory_order_release);
  g_texts.push_back(std::move(copy));
}

void UnregisterTemporary(const std::filesystem::path& path) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  for (Slot* s = g_slots.load(std::memory_order_acquire); s; s = s->next) {
    const char* text = s->path.load(std::memory_order_relaxed);
    if (text && SameText(text, path.c_str())) {
      s->path.store(nullptr, std::memory_order_release);
      return;
    }
  }
}

int RegisteredTemporaries() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  int n = 0;
  for (Slot* s = g_slots.load(std::memory_order_acquire); s; s = s->next)
    n += s->path.load(std::memory_order_relaxed) != nullptr;
  return n;
}

void RegisterChild(int pid) {
  for (std::atomic<int>& slot : g_children) {
    int empty = 0;
    if (slot.compare_exchange_strong(empty, pid)) return;
  }
}

void UnregisterChild(int pid) {
  for (std::atomic<int>& slot : g_children) {
    int expected = pid;
    if (slot.compare_exchange_strong(expected, 0)) return;
  }
}

void RemoveTemporaries() noexcept {
  const int saved_errno = errno;
  for (std::atomic<int>& slot : g_children) {
    const int pid = slot.exchange(0);
    if (pid <= 0) continue;
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
  for (Slot* s = g_slots.load(std::memory_order_acquire); s; s = s->next)
    if (const char* text = s->path.load(std::memory_order_acquire)) RemoveAt(AT_FDCWD, text, 0);
  errno = saved_errno;
}

void EndWithSignal(int signal) noexcept {
  RemoveTemporaries();
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  sigemptyset(&default_action.sa_mask);
  ::sigaction(signal, &default_action, nullptr);
  sigset_t only;
  sigemptyset(&only);
  sigaddset(&only, signal);
  ::pthread_sigmask(SIG_UNBLOCK, &only, nullptr);
  ::raise(signal);
  ::_exit(128 + signal);  // a signal whose default action does not end the process
}

void RemoveTemporariesOnSignal() {
  for (const int signal : kEndingSignals) {
    struct sigaction current {};
    if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = OnEndingSignal;
    sigemptyset(&action.sa_mask);
    // Every other ending signal waits while the temporaries are removed.
    for (const int other : kEndingSignals) sigaddset(&action.sa_mask, other);
    ::sigaction(signal, &action, nullptr);
  }
}

}  // namespace avp
