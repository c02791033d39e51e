#include "cli/staged_output.hpp"

#include <fmt/format.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace ptsurg::cli {
namespace {

// ---- signal-time cleanup: a fixed table of paths, filled in normal context ----

constexpr std::size_t kMaxPaths = 256;
constexpr std::size_t kMaxPathLen = 4096;
std::array<std::array<char, kMaxPathLen>, kMaxPaths> g_paths{};
volatile std::sig_atomic_t g_path_count = 0;
volatile std::sig_atomic_t g_cleanup_armed = 0;

extern "C" void cleanup_and_reraise(int sig) {
  if (g_cleanup_armed) {
    for (int i = g_path_count - 1; i >= 0; --i) {
      const char* p = g_paths[static_cast<std::size_t>(i)].data();
      if (::unlink(p) != 0) ::rmdir(p);
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void remember(const fs::path& p) {
  const std::string s = p.string();
  if (g_path_count >= static_cast<std::sig_atomic_t>(kMaxPaths) || s.size() >= kMaxPathLen) return;
  auto& slot = g_paths[static_cast<std::size_t>(g_path_count)];
  std::memcpy(slot.data(), s.c_str(), s.size() + 1);
  g_path_count = g_path_count + 1;  // publish after the string is complete
}

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = cleanup_and_reraise;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
}

std::string errno_text(int err) { return std::strerror(err); }

/// --force replaces only an empty directory or an earlier ptsurg output.
bool looks_like_output(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_empty(dir, ec) && !ec) return true;
  return fs::exists(dir / "metrics.json", ec) || fs::exists(dir / "comparison.json", ec);
}

}  // namespace

StagedOutput::StagedOutput(const std::string& out, bool force) : spelled_(out), force_(force) {
  if (out.empty()) throw UsageError("--out: the output directory must not be empty");
  {
    fs::path spelled(out);
    if (!spelled.has_filename()) spelled = spelled.parent_path();  // "dir/" → "dir"
    if (spelled.filename() == "." || spelled.filename() == "..")
      throw UsageError(fmt::format("--out {}: name a directory to create, not '.' or '..'", out));
  }
  fs::path target = fs::absolute(fs::path(out)).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();  // "dir/" → "dir"
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == ".." || target == target.root_path())
    throw UsageError(fmt::format("--out {}: name a directory to create", out));
  target_ = target;

  const fs::path parent = target_.parent_path();
  struct stat st {};
  if (::stat(parent.c_str(), &st) != 0)
    throw UsageError(fmt::format("--out {}: cannot use parent directory {}: {}", out,
                                 parent.string(), errno_text(errno)));
  if (!S_ISDIR(st.st_mode))
    throw UsageError(
        fmt::format("--out {}: {} is not a directory", out, parent.string()));

  if (::lstat(target_.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw UsageError(fmt::format("--out {}: exists and is not a directory (not replacing it)", out));
    if (!force_)
      throw UsageError(fmt::format("--out {}: already exists (use --force to replace it)", out));
    if (!looks_like_output(target_))
      throw UsageError(fmt::format(
          "--out {}: exists and is not a ptsurg output (no metrics.json or comparison.json); "
          "not replacing it, even with --force",
          out));
  } else if (errno != ENOENT) {
    throw UsageError(fmt::format("--out {}: {}", out, errno_text(errno)));
  }

  std::string templ = (parent / ("." + name + ".ptsurg-tmp-XXXXXX")).string();
  if (::mkdtemp(templ.data()) == nullptr)
    throw UsageError(fmt::format("--out {}: cannot write in {}: {}", out, parent.string(),
                                 errno_text(errno)));
  staging_ = templ;
  // mkdtemp makes the directory 0700; give it the permissions of a mkdir.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::chmod(staging_.c_str(), 0777 & ~mask);

  g_path_count = 0;
  remember(staging_);
  install_handlers();
  g_cleanup_armed = 1;
}

StagedOutput::~StagedOutput() {
  g_cleanup_armed = 0;
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedOutput::register_path(const fs::path& p) { remember(p); }

void StagedOutput::commit() {
  const bool exists = ::access(target_.c_str(), F_OK) == 0;
  g_cleanup_armed = 0;  // from here on the staging directory may become DIR
  if (exists && force_) {
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      std::error_code ec;
      fs::remove_all(staging_, ec);  // now the previous DIR
      return;
    }
    if (errno != EINVAL && errno != ENOSYS && errno != ENOENT)
      throw std::runtime_error(fmt::format("cannot replace {}: {}", spelled_, errno_text(errno)));
    if (errno != ENOENT) {
      // No RENAME_EXCHANGE on this filesystem: move the old DIR aside first.
      std::string aside = (target_.parent_path() / ("." + target_.filename().string() +
                                                    ".ptsurg-old-XXXXXX"))
                              .string();
      if (::mkdtemp(aside.data()) == nullptr || ::rename(target_.c_str(), aside.c_str()) != 0)
        throw std::runtime_error(fmt::format("cannot replace {}: {}", spelled_, errno_text(errno)));
      if (::rename(staging_.c_str(), target_.c_str()) != 0) {
        const int err = errno;
        ::rename(aside.c_str(), target_.c_str());
        throw std::runtime_error(fmt::format("cannot replace {}: {}", spelled_, errno_text(err)));
      }
      committed_ = true;
      std::error_code ec;
      fs::remove_all(aside, ec);
      return;
    }
  }
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
    if (errno == EEXIST || errno == ENOTEMPTY)
      throw std::runtime_error(
          fmt::format("{} appeared while running; not replaced (use --force)", spelled_));
    if ((errno != EINVAL && errno != ENOSYS) || ::rename(staging_.c_str(), target_.c_str()) != 0)
      throw std::runtime_error(fmt::format("cannot create {}: {}", spelled_, errno_text(errno)));
  }
  committed_ = true;
}

}  // namespace ptsurg::cli
