#pragma once
// All-or-nothing output directory for `ptsurg sim/compare --out DIR`.
//
// The constructor checks DIR before any work is done and creates a hidden
// staging directory beside it (same filesystem): DIR/../.NAME.ptsurg-tmp-XXXXXX.
// Everything is written there; commit() renames it to DIR in one step (with
// --force an existing DIR is swapped out atomically, then deleted). If the run
// fails, the destructor deletes the staging directory, so DIR is either the
// complete output or untouched. SIGINT/SIGTERM/SIGHUP during the run also
// delete the staging directory (see register_path) before the process dies.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace ptsurg::cli {

/// Bad command-line input: exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StagedOutput {
 public:
  /// Throws UsageError when DIR cannot be produced: empty, "." or "..", parent
  /// missing or not a directory, not writable, or DIR already exists (unless
  /// `force`, and then only if DIR is a directory).
  StagedOutput(const std::string& out, bool force);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  /// The staging directory to write into.
  const std::filesystem::path& dir() const { return staging_; }
  /// The final directory (absolute).
  const std::filesystem::path& target() const { return target_; }
  /// As the user spelled it, for messages.
  const std::string& spelled() const { return spelled_; }

  /// Records a file or directory created inside dir(), in creation order, so
  /// that a signal handler can remove it (async-signal-safe: unlink/rmdir).
  void register_path(const std::filesystem::path& p);

  /// Moves the staging directory into place. Throws std::runtime_error.
  void commit();

 private:
  std::string spelled_;
  std::filesystem::path target_, staging_;
  bool force_ = false;
  bool committed_ = false;
};

}  // namespace ptsurg::cli
