#pragma once
// Identity in the record (docs/security.md): under DDS-Security access control a
// sample of a topic that exactly one identity may publish can only have come from a
// participant authenticated as that identity. The plant logs it behind applied
// safety and fault commands, the supervisor journals it behind operator requests.

#include "security/keystore.hpp"
#include "services/common/dds_participant.hpp"

#include <optional>
#include <string>

namespace ptsurg::services {

/// " [CN=ptsurg_<identity>]": the authenticated identity behind any sample the secured
/// participant `p` receives on `topic` (its only permitted publisher); "" when `p` is
/// open or several identities may publish `topic`.
inline std::string authenticated_publisher(const Participant& p, const std::string& topic) {
  if (p.identity().empty()) return "";
  std::optional<std::string> who;
  for (const auto& g : security::grants())
    for (const auto& t : g.publish)
      if (t == topic) {
        if (who) return "";
        who = g.identity;
      }
  return who ? " [" + security::subject_of(*who) + "]" : "";
}

}  // namespace ptsurg::services
