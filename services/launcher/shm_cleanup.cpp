#include "services/launcher/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <regex>
#include <system_error>

namespace ptsurg::services::launcher {

namespace fs = std::filesystem;

bool is_locked(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
  if (fd < 0) return true;  // cannot tell: leave it
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!locked) ::flock(fd, LOCK_UN);
  ::close(fd);
  return locked;
}

namespace {

void remove_file(const fs::path& p, ShmCleanup& out) {
  std::error_code ec;
  if (fs::remove(p, ec)) out.removed.push_back(p.filename().string());
}

}  // namespace

ShmCleanup clean_zombie_shm(const fs::path& dir, std::chrono::seconds min_age) {
  ShmCleanup out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}(_el|_sl)$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}(_el|_sl)$");
  std::vector<fs::path> locks;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, segment_lock) || std::regex_match(name, port_lock)) locks.push_back(entry.path());
  }
  const auto now = fs::file_time_type::clock::now();
  for (const auto& lock : locks) {
    if (!fs::exists(lock, ec)) continue;  // removed with a sibling lock
    // A participant being created right now may not hold its lock yet: leave young files.
    const auto written = fs::last_write_time(lock, ec);
    if (ec || now - written < min_age) {
      ++out.in_use;
      continue;
    }
    if (is_locked(lock)) {
      ++out.in_use;
      continue;
    }
    const std::string name = lock.filename().string();
    const std::string base = name.substr(0, name.size() - 3);
    remove_file(dir / base, out);
    remove_file(lock, out);
    if (std::regex_match(name, port_lock)) {
      remove_file(dir / ("sem." + base + "_mutex"), out);
      ++out.zombie_ports;
    } else {
      ++out.zombie_segments;
    }
  }
  return out;
}

std::vector<std::string> clean_orphan_ports(int domain_id, const fs::path& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return removed;
  // RTPS ports of a domain: 7400 + 250·d + [0, 250) (the shared-memory transport uses the same numbers).
  const long first = 7400L + 250L * domain_id, last = first + 249;
  static const std::regex port("^fastrtps_port([0-9]{1,5})$");
  std::vector<fs::path> candidates;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_match(name, m, port)) continue;
    const long n = std::stol(m[1]);
    if (n < first || n > last) continue;
    if (fs::exists(dir / (name + "_el"), ec) || fs::exists(dir / (name + "_sl"), ec)) continue;
    candidates.push_back(entry.path());
  }
  for (const auto& p : candidates) {
    const std::string name = p.filename().string();
    if (fs::remove(p, ec)) removed.push_back(name);
    if (fs::remove(dir / ("sem." + name + "_mutex"), ec)) removed.push_back("sem." + name + "_mutex");
  }
  return removed;
}

}  // namespace ptsurg::services::launcher
