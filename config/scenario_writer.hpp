#pragma once
// A Scenario back to a scenario file (the effective configuration of a run,
// written beside its outputs), walking the same table as the loader.

#include "core/sim/scenario.hpp"

#include <string>

namespace ptsurg::config {

/// The scenario as a YAML document in the file schema, every key written out,
/// numbers in shortest round-trip form, so that
/// parse_scenario(dump_scenario(s), ...) reproduces s exactly.
std::string dump_scenario(const core::sim::Scenario& scenario);

}  // namespace ptsurg::config
