#pragma once
// Shared by the DDS tests that start the four services with the launcher: a
// temporary directory removed at scope exit, and the launch options of a lockstep
// run of step.yaml on its own domain with the loopback/shared-memory test profile.

#include "services/launcher/launcher.hpp"

#include <catch2/catch.hpp>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace ptsurg::testing {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ptsurg-launch-test-XXXXXX").string();
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

inline const std::string kSourceDir = PTSURG_SOURCE_DIR;
inline const std::string kStepScenario = kSourceDir + "/deploy/scenarios/step.yaml";

inline services::launcher::LaunchOptions launch_options(int domain, const std::vector<std::string>& overrides,
                                                        const std::filesystem::path& logs) {
  services::launcher::LaunchOptions o;
  o.scenario_file = kStepScenario;
  o.overrides = overrides;
  o.clock = services::ClockMode::kLockstep;
  o.transport.domain_id = domain;
  o.transport.qos_file = kSourceDir + "/deploy/qos/ptsurg_qos.xml";
  o.transport.profile = "ptsurg_test";
  o.service_dir = PTSURG_TEST_SERVICE_DIR;
  o.log_dir = logs;
  o.startup_timeout_s = 20.0;
  o.step_timeout_s = 10.0;
  o.grace_s = 3.0;
  return o;
}

}  // namespace ptsurg::testing
