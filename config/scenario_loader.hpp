#pragma once
// Scenario files (deploy/scenarios/*.yaml) to a validated core::sim::Scenario.
//
// The file is a YAML mapping whose keys are the Scenario fields, key for key
// (the table is config/scenario_schema.hpp); every key is optional and keeps
// the struct default. Overrides `path.to.key=value` (the CLI's --set) are
// applied after the file, in order; the value is parsed as YAML, so scalars
// (`0.2`, `smc`, `.inf`) and flow collections (`[5, 5]`, `{tp_s: 0.2}`) work.
// A mapping value merges into the current struct; a list value replaces the
// whole list. A list element is addressed by its index: `reference.steps.1.t_s`
// (or `reference.steps[1].t_s`).
//
// Every failure throws ScenarioError with a one-line message
//   <file>: <dotted.key>: <reason, with the allowed values or range>
// (suffixed with "(from --set key=value)" when an override caused it):
// missing/unreadable file, malformed YAML (line and column), a top level that
// is not a mapping, an unknown key (the allowed keys at that level are listed),
// a duplicate key, a wrong type or list length, a non-finite number (only
// Profile::until_s may be .inf), and any core validate() failure.

#include "core/sim/scenario.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace ptsurg::config {

class ScenarioError : public std::runtime_error {
 public:
  /// `key` may be empty for errors about the file as a whole.
  ScenarioError(std::string source, std::string key, std::string reason);
  const std::string& source() const noexcept { return source_; }  ///< the file path
  const std::string& key() const noexcept { return key_; }        ///< dotted key, or ""
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string source_, key_, reason_;
};

/// Loads `path`, applies `overrides` ("path.to.key=value") in order, validates.
core::sim::Scenario load_scenario(const std::string& path,
                                  const std::vector<std::string>& overrides = {});

/// Same as load_scenario, from YAML text; `source` names it in messages.
core::sim::Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                                   const std::vector<std::string>& overrides = {});

/// The names accepted by controller.kind (and the CLI's --controller), in order.
std::vector<std::string> controller_names();

}  // namespace ptsurg::config
