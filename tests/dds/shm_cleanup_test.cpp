// Zombie shared-memory files (services/launcher/shm_cleanup.hpp): a Fast DDS
// segment or port whose lock file nobody holds is removed with its siblings;
// one whose lock is held, or that is younger than the age guard, stays.

#include "services/launcher/shm_cleanup.hpp"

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
