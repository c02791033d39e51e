#pragma once
// Removal of the Fast DDS shared-memory files a killed process leaves in
// /dev/shm (what `fastdds shm clean` does). Each segment fastrtps_<16 hex> and
// each port fastrtps_port<N> has a lock file (_el or _sl) that its owner keeps
// locked while it is alive; a lock file nobody holds marks a zombie, and it is
// removed with its segment (and, for a port, its sem.<port>_mutex). Files of
// live participants, including this process's, stay.

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace ptsurg::services::launcher {

struct ShmCleanup {
  std::size_t zombie_segments = 0;
  std::size_t zombie_ports = 0;
  std::size_t in_use = 0;
  std::vector<std::string> removed;  ///< file names removed
};

/// Scans `dir` (default /dev/shm) and removes zombie Fast DDS files whose lock
/// file is at least `min_age` old (a participant being created may not hold its
/// lock yet).
ShmCleanup clean_zombie_shm(const std::filesystem::path& dir = "/dev/shm",
                            std::chrono::seconds min_age = std::chrono::seconds(2));

/// Removes the port segments fastrtps_port<N> (and their sem.*_mutex) of DDS
/// domain `domain_id` that have no lock file at all: nobody listens on them; a
/// writer re-created them to reach a participant that was killed. Call it only
/// when no participant of that domain is alive. Returns the file names removed.
std::vector<std::string> clean_orphan_ports(int domain_id, const std::filesystem::path& dir = "/dev/shm");

/// True if some process holds a lock on `file` (flock, as Fast DDS does).
bool is_locked(const std::filesystem::path& file);

}  // namespace ptsurg::services::launcher
