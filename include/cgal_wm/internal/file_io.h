// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_FILE_IO_H
#define CGAL_WM_INTERNAL_FILE_IO_H

// File-system details behind io.h: temporary files that are renamed into place together (and
// that a signal handler can remove), a guard that keeps CGAL's messages off std::cerr, and
// the path helpers of the readers and writers (mesh_file_checks.h has the checks made before
// a mesh file is handed to CGAL's readers). POSIX (mkstemp, fsync, sigaction).

#include <cgal_wm/exceptions.h>

#include <atomic>
#include <mutex>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cgal_wm {
namespace internal {

inline std::string lower_case(std::string s)
{
  for (auto& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

inline std::string file_extension(const std::string& path)
{
  return lower_case(std::filesystem::path(path).extension().string());
}

// The mesh formats io.h reads and writes, by lower-case extension, and how messages name them.
inline bool is_mesh_extension(const std::string& ext)
{
  for (const char* e : {".off", ".obj", ".ply", ".stl", ".ts"})
    if (ext == e) return true;
  return false;
}
constexpr const char* mesh_extension_hint = "use .off, .obj, .ply, .stl or .ts";

// The process-wide recursive lock Silence_cerr holds while std::cerr is redirected.
inline std::recursive_mutex& cerr_mutex()
{
  static std::recursive_mutex m;
  return m;
}

// Redirects std::cerr into a buffer for its lifetime (CGAL's readers and writers report there).
// std::cerr is global: two threads swapping its buffer at once could each restore the other's,
// leaving std::cerr on a destroyed buffer. A process-wide recursive lock (held for the object's
// lifetime, nested uses in one thread allowed) makes the swaps strictly nested.
class Silence_cerr {
public:
  Silence_cerr() : lock_(cerr_mutex()), old_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~Silence_cerr() { std::cerr.rdbuf(old_); }
  Silence_cerr(const Silence_cerr&) = delete;
  Silence_cerr& operator=(const Silence_cerr&) = delete;
  std::string first_line() const
  {
    const std::string s = buffer_.str();
    const std::string line = s.substr(0, s.find('\n'));
    return line.empty() ? std::string("no reason given") : line;
  }

private:
  std::unique_lock<std::recursive_mutex> lock_; // first: taken before, released after the swap
  std::ostringstream buffer_;
  std::streambuf* old_;
};

// Held while writing to std::cerr from a thread that runs beside readers or writers of io.h:
// waits until no Silence_cerr has std::cerr redirected, so the text is not swallowed by it.
class Cerr_lock {
public:
  Cerr_lock() : lock_(cerr_mutex()) {}

private:
  std::lock_guard<std::recursive_mutex> lock_;
};

inline std::string errno_text(int e) { return std::strerror(e); }

// The signals on which the temporary files of the writes under way are removed.
constexpr int termination_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// Blocks the termination signals in the calling thread for its lifetime, so that a step (a
// file created and registered, a pair of renames) is not cut in the middle by them.
class Termination_signals_blocked {
public:
  Termination_signals_blocked()
  {
    sigset_t set;
    sigemptyset(&set);
    for (int s : termination_signals) sigaddset(&set, s);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~Termination_signals_blocked() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  Termination_signals_blocked(const Termination_signals_blocked&) = delete;
  Termination_signals_blocked& operator=(const Termination_signals_blocked&) = delete;

private:
  sigset_t old_;
};

// The paths of the temporary files that exist now, readable from a signal handler: a fixed
// table, no allocation and no lock. A slot is free (0), being filled (1) or holds a path (2);
// std::atomic<int> is lock-free, hence async-signal-safe.
struct Temporary_slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
constexpr std::size_t temporary_slot_count = 16;
inline Temporary_slot temporary_slots[temporary_slot_count];

// Records `path` in a free slot; returns the slot, or -1 when the table is full or the path
// too long (the file is then still removed by its owner, but not from a signal handler).
inline int register_temporary(const std::string& path)
{
  if (path.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < temporary_slot_count; ++i) {
    int free_slot = 0;
    if (!temporary_slots[i].state.compare_exchange_strong(free_slot, 1)) continue;
    std::memcpy(temporary_slots[i].path, path.c_str(), path.size() + 1);
    temporary_slots[i].state.store(2);
    return int(i);
  }
  return -1;
}

inline void unregister_temporary(int slot)
{
  if (slot >= 0) temporary_slots[slot].state.store(0);
}

// Removes every registered temporary file. Async-signal-safe (atomic loads and unlink()).
inline void unlink_registered_temporaries() noexcept
{
  for (auto& slot : temporary_slots)
    if (slot.state.load() == 2) ::unlink(slot.path);
}

// The handler: removes the temporaries, then lets the signal take its default course (the
// disposition was reset on entry by SA_RESETHAND; the signal raised again is delivered when
// the handler returns, and ends the process as it would have ended without the handler).
inline void remove_temporaries_and_reraise(int sig)
{
  unlink_registered_temporaries();
  ::raise(sig);
}

// Temporary files created next to their targets, renamed into place by commit(); whatever
// this object created and did not commit is removed on destruction. While they exist, their
// paths are registered for remove_temporaries_and_reraise(); the renames of commit() run with
// the termination signals blocked, so that such a signal leaves all targets or none renamed.
class Temporary_files {
public:
  Temporary_files() = default;
  Temporary_files(const Temporary_files&) = delete;
  Temporary_files& operator=(const Temporary_files&) = delete;
  ~Temporary_files() { remove_all(); }

  // Writes `content` to a new temporary file in the directory of `target`, synced to disk.
  void create(const std::string& target, const std::string& content)
  {
    namespace fs = std::filesystem;
    const fs::path t(target);
    if (t.filename().empty()) throw Io_error("cgal_wm: cannot write '" + target + "': not a file name");
    const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw Io_error("cgal_wm: cannot write '" + target + "': the directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(t, ec)) throw Io_error("cgal_wm: cannot write '" + target + "': it is a directory");
    Entry entry{(dir / ".cgal_wm-XXXXXX").string(), target, -1, false};
    entries_.reserve(entries_.size() + 1); // so that nothing throws between mkstemp and the entry
    int fd = -1;
    {
      const Termination_signals_blocked blocked; // no signal between creating and registering
      fd = ::mkstemp(&entry.temp[0]);
      if (fd < 0) throw Io_error("cgal_wm: cannot write '" + target + "': " + errno_text(errno));
      entry.slot = register_temporary(entry.temp);
      entries_.push_back(std::move(entry));
    }
    const mode_t mask = ::umask(0);
    ::umask(mask);
    int err = ::fchmod(fd, 0666 & ~mask) == 0 ? 0 : errno;
    for (std::size_t done = 0; err == 0 && done < content.size();) {
      const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) err = n < 0 ? errno : EIO;
      else done += std::size_t(n);
    }
    if (err == 0 && ::fsync(fd) != 0) err = errno;
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err) throw Io_error("cgal_wm: cannot write '" + target + "': " + errno_text(err));
  }

  // Renames every temporary file onto its target, in creation order, then syncs the
  // directories. On failure the temporaries and the targets renamed are removed.
  void commit()
  {
    const Termination_signals_blocked blocked;
    for (auto& e : entries_) {
      if (::rename(e.temp.c_str(), e.target.c_str()) != 0) {
        const std::string message = "cgal_wm: cannot move the output into place at '" + e.target + "': " + errno_text(errno);
        remove_all(); // still blocked: a signal now cannot leave some targets renamed
        throw Io_error(message);
      }
      e.renamed = true;
      unregister_temporary(e.slot);
      e.slot = -1;
    }
    for (const auto& e : entries_) {
      const auto dir = std::filesystem::path(e.temp).parent_path();
      const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
      if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
      }
    }
    entries_.clear();
  }

private:
  // Removes the temporaries and the targets renamed so far, and forgets them.
  void remove_all() noexcept
  {
    const Termination_signals_blocked blocked;
    for (const auto& e : entries_) {
      ::unlink((e.renamed ? e.target : e.temp).c_str());
      unregister_temporary(e.slot);
    }
    entries_.clear();
  }

  struct Entry {
    std::string temp, target;
    int slot; // in temporary_slots, -1 when not registered
    bool renamed;
  };
  std::vector<Entry> entries_;
};

// Installs remove_temporaries_and_reraise() for each termination signal whose disposition is
// the default one (an ignored signal stays ignored, another handler is kept).
inline void install_temporary_removal()
{
  for (int s : termination_signals) {
    struct sigaction old;
    if (::sigaction(s, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
    struct sigaction act;
    std::memset(&act, 0, sizeof act);
    act.sa_handler = &remove_temporaries_and_reraise;
    sigemptyset(&act.sa_mask);
    for (int t : termination_signals) sigaddset(&act.sa_mask, t);
    act.sa_flags = SA_RESETHAND;
    ::sigaction(s, &act, nullptr);
  }
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_FILE_IO_H
