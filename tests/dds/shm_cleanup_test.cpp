// Zombie shared-memory files (services/launcher/shm_cleanup.hpp): a Fast DDS
// segment or port whose lock file nobody holds is removed with its siblings;
// one whose lock is held, or that is younger than the age guard, stays.

#include "services/launcher/shm_cleanup.hpp"
#include "services/common/dds_participant.hpp"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace fs = std::filesystem;
using namespace ptsurg::services::launcher;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ptsurg-shm-test-XXXXXX").string();
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void touch(const fs::path& p) { std::ofstream(p) << "x"; }

}  // namespace

TEST_CASE("zombie segments and ports are removed and live ones stay", "[shm]") {
  TempDir dir;
  const fs::path d = dir.path;
  // a zombie segment and a zombie port
  touch(d / "fastrtps_0123456789abcdef");
  touch(d / "fastrtps_0123456789abcdef_el");
  touch(d / "fastrtps_port7411");
  touch(d / "fastrtps_port7411_el");
  touch(d / "sem.fastrtps_port7411_mutex");
  // a live segment: its lock is held (by this process, through another descriptor)
  touch(d / "fastrtps_fedcba9876543210");
  touch(d / "fastrtps_fedcba9876543210_el");
  const int fd = ::open((d / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
  // files that are not Fast DDS's
  touch(d / "other_file");
  touch(d / "fastrtps_short_el");

  CHECK(is_locked(d / "fastrtps_fedcba9876543210_el"));
  CHECK_FALSE(is_locked(d / "fastrtps_0123456789abcdef_el"));

  const ShmCleanup c = clean_zombie_shm(d, std::chrono::seconds(0));
  ::close(fd);
  CHECK(c.zombie_segments == 1);
  CHECK(c.zombie_ports == 1);
  CHECK(c.in_use == 1);
  CHECK_FALSE(fs::exists(d / "fastrtps_0123456789abcdef"));
  CHECK_FALSE(fs::exists(d / "fastrtps_0123456789abcdef_el"));
  CHECK_FALSE(fs::exists(d / "fastrtps_port7411"));
  CHECK_FALSE(fs::exists(d / "fastrtps_port7411_el"));
  CHECK_FALSE(fs::exists(d / "sem.fastrtps_port7411_mutex"));
  CHECK(fs::exists(d / "fastrtps_fedcba9876543210"));
  CHECK(fs::exists(d / "fastrtps_fedcba9876543210_el"));
  CHECK(fs::exists(d / "other_file"));
  CHECK(fs::exists(d / "fastrtps_short_el"));
}

TEST_CASE("young lock files are left alone (a participant may be starting)", "[shm]") {
  TempDir dir;
  touch(dir.path / "fastrtps_0123456789abcdef");
  touch(dir.path / "fastrtps_0123456789abcdef_el");
  const ShmCleanup c = clean_zombie_shm(dir.path, std::chrono::seconds(60));
  CHECK(c.zombie_segments == 0);
  CHECK(fs::exists(dir.path / "fastrtps_0123456789abcdef"));
}

TEST_CASE("a missing directory is not an error", "[shm]") {
  const ShmCleanup c = clean_zombie_shm("/nonexistent/ptsurg/shm");
  CHECK(c.removed.empty());
}

TEST_CASE("orphan ports of the run's domain are removed and other ports stay", "[shm]") {
  TempDir dir;
  const fs::path d = dir.path;
  // domain 46: ports 18900-19149
  touch(d / "fastrtps_port18910");  // orphan: no lock file
  touch(d / "sem.fastrtps_port18910_mutex");
  touch(d / "fastrtps_port18912");  // a listener's port: its lock file exists
  touch(d / "fastrtps_port18912_el");
  touch(d / "fastrtps_port7410");   // another domain
  const auto removed = clean_orphan_ports(46, d);
  CHECK(removed.size() == 2);
  CHECK_FALSE(fs::exists(d / "fastrtps_port18910"));
  CHECK_FALSE(fs::exists(d / "sem.fastrtps_port18910_mutex"));
  CHECK(fs::exists(d / "fastrtps_port18912"));
  CHECK(fs::exists(d / "fastrtps_port7410"));
}

// A restarted service must not take the participant id (the port numbers) of a
// killed one: Fast DDS 2.9.1 would unlink the killed one's port and create a new
// one while the survivors keep writing to the unlinked copy
// (services/common/dds_participant.hpp, unused_participant_id).
TEST_CASE("a participant takes the lowest id without port files of its domain", "[shm]") {
  using ptsurg::services::unused_participant_id;
  TempDir dir;
  auto touch = [&](const std::string& n) { std::ofstream(dir.path / n) << "x"; };
  CHECK(unused_participant_id(0, dir.path.string()) == 0);
  // Domain 0: id 0 has ports 7410 (metatraffic) and 7411 (user), id 1 7412/7413, id 2 7414/7415.
  touch("fastrtps_port7410");  // a live or killed participant 0: both ports count
  touch("fastrtps_port7413");  // only the user port of id 1 left
  touch("fastrtps_port7400");  // the domain's multicast port is no participant's
  CHECK(unused_participant_id(0, dir.path.string()) == 2);
  // Another domain's ports (domain 1 starts at 7650) do not count, and the other way round.
  CHECK(unused_participant_id(1, dir.path.string()) == 0);
  touch("fastrtps_port7660");
  touch("fastrtps_port7663");
  CHECK(unused_participant_id(1, dir.path.string()) == 2);
  CHECK(unused_participant_id(0, dir.path.string()) == 2);
  // Lock files and semaphores are not ports.
  touch("fastrtps_port7414_el");
  touch("sem.fastrtps_port7415_mutex");
  CHECK(unused_participant_id(0, dir.path.string()) == 2);
  // Every id of the domain taken: none (the caller leaves the choice to Fast DDS).
  for (int id = 0; id < 120; ++id) touch("fastrtps_port" + std::to_string(7400 + 10 + 2 * id));
  CHECK(unused_participant_id(0, dir.path.string()) == -1);
  CHECK(unused_participant_id(0, (dir.path / "missing").string()) == 0);
}
