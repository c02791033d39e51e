#pragma once
// The service processes of one `ptsurg run`: started with fork/exec, their
// stdout and stderr in a log file each, killed with the launcher if it dies
// (PR_SET_PDEATHSIG), and stopped with SIGTERM, then SIGKILL after a grace
// period. The destructor stops whatever is still running.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ptsurg::services::launcher {

struct ExitStatus {
  bool signaled = false;
  int code = 0;    ///< exit code, or the signal number when signaled
  bool ok() const { return !signaled && code == 0; }
  std::string describe() const;  ///< "exit code 2" / "killed by signal 9 (Killed)"
};

class ChildProcess {
 public:
  /// Starts `argv[0]` with `argv`, output appended to `log_file`. Throws std::runtime_error.
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::filesystem::path& log_file);
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  const std::filesystem::path& log_file() const { return log_file_; }

  /// Reaps the process if it has ended; its status once it has.
  std::optional<ExitStatus> poll();
  /// SIGTERM, wait up to `grace`, then SIGKILL; returns the status.
  ExitStatus stop(std::chrono::milliseconds grace);
  /// Waits up to `timeout` for the process to end by itself.
  std::optional<ExitStatus> wait_for(std::chrono::milliseconds timeout);
  /// Whether stop() had to send SIGKILL.
  bool was_killed() const { return killed_; }

 private:
  std::string name_;
  std::filesystem::path log_file_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
  bool killed_ = false;
};

/// The last `lines` non-empty lines of a text file, joined with " | ".
std::string tail_of(const std::filesystem::path& file, int lines = 3);

}  // namespace ptsurg::services::launcher
