// Safe output (output.hpp): target resolution, temporary files and the signal handler
// that removes them.
#include "hexdual/core/output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>

#include "hexdual/core/error.hpp"

namespace hexdual {

namespace {

// ---- the registry of temporary files, read by the signal handler ----
// A slot is claimed (state 1) by a writer, filled, then published (state 2); the handler
// unlinks published slots only. Fixed storage: a handler may not allocate.
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
std::array<std::atomic<int>, kSlots> g_state{};
char g_paths[kSlots][kPathMax];

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_state[static_cast<std::size_t>(i)].load() == 2) ::unlink(g_paths[i]);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      if (!(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL) {
        struct sigaction sa {};
        sa.sa_handler = remove_temporaries_and_reraise;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND;
        ::sigaction(sig, &sa, nullptr);
      }
    }
  });
}

int register_temporary(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  install_handlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_state[static_cast<std::size_t>(i)].compare_exchange_strong(expected, 1)) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      g_state[static_cast<std::size_t>(i)].store(2);
      return i;
    }
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_state[static_cast<std::size_t>(slot)].store(0);
}

std::string dir_of(const std::string& p) {
  const auto slash = p.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}

[[noreturn]] void fail(const std::string& path, const std::string& why) { throw Error(escape_text(path, 200) + ": " + why); }

/// Follows symbolic links from `path` (at most 40, as the kernel does) to a path that is
/// not a link; st is its lstat, or st_mode 0 when it does not exist.
std::string follow_links(const std::string& path, struct stat& st) {
  std::string p = path;
  for (int hops = 0;; ++hops) {
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) fail(path, std::string("cannot be written: ") + std::strerror(errno));
      st.st_mode = 0;
      return p;
    }
    if (!S_ISLNK(st.st_mode)) return p;
    if (hops == 40) fail(path, "too many levels of symbolic links");
    char buf[kPathMax];
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
    if (n < 0) fail(path, std::string("cannot read the symbolic link: ") + std::strerror(errno));
    const std::string link(buf, static_cast<std::size_t>(n));
    p = link.front() == '/' ? link : dir_of(p) + "/" + link;
  }
}

}  // namespace

OutputFile::OutputFile(const std::string& path) : path_(path) {
  if (path.empty()) throw Error("empty output path");
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    direct_ = true;
    close_fd_ = false;
    seekable_ = ::lseek(fd_, 0, SEEK_CUR) >= 0;
    return;
  }
  struct stat st {};
  target_ = follow_links(path, st);
  const mode_t type = st.st_mode & S_IFMT;
  if (type == S_IFDIR) fail(path, "is a directory");
  if (type == S_IFBLK) fail(path, "is a block device: not written");
  if (type == S_IFSOCK) fail(path, "is a socket: not written");
  if (type == S_IFIFO || type == S_IFCHR) {
    fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0) fail(path, std::string("cannot open for writing: ") + std::strerror(errno));
    direct_ = true;
    seekable_ = type == S_IFCHR && ::lseek(fd_, 0, SEEK_CUR) >= 0 && !::isatty(fd_);
    return;
  }
  static std::atomic<unsigned> counter{0};
  tmp_ = target_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  // O_EXCL: never clobber an existing file of that name.
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(path, std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
  slot_ = register_temporary(tmp_);
  if (type == S_IFREG) (void)::fchmod(fd_, st.st_mode & 07777);
}

OutputFile::~OutputFile() { abandon(); }

void OutputFile::abandon() noexcept {
  if (fd_ >= 0 && close_fd_) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) {
    ::unlink(tmp_.c_str());
    tmp_.clear();
  }
  unregister_temporary(slot_);
  slot_ = -1;
}

void OutputFile::commit() {
  if (fd_ < 0) fail(path_, "already written");
  int rc = 0;
  if (close_fd_) rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) {
    const int e = errno;
    abandon();
    fail(path_, std::string("write failed: ") + std::strerror(e));
  }
  if (tmp_.empty()) return;
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
    const int e = errno;
    abandon();
    fail(path_, std::string("cannot rename into place: ") + std::strerror(e));
  }
  tmp_.clear();
  unregister_temporary(slot_);
  slot_ = -1;
}

void write_output_file(const std::string& path, std::string_view bytes) {
  OutputFile out(path);
  while (!bytes.empty()) {
    const ssize_t w = ::write(out.fd(), bytes.data(), bytes.size());
    if (w < 0) {
      if (errno == EINTR) continue;
      fail(path, std::string("write failed: ") + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(w));
  }
  out.commit();
}

}  // namespace hexdual
