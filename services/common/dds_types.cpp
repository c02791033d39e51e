#include "services/common/dds_types.hpp"

namespace ptsurg::services {

const char* to_string(idl::ServiceState s) {
  switch (s) {
    case idl::SERVICE_STATE_CONFIGURED: return "configured";
    case idl::SERVICE_STATE_ACTIVE: return "active";
    case idl::SERVICE_STATE_READY: return "ready";
    case idl::SERVICE_STATE_RUNNING: return "running";
    case idl::SERVICE_STATE_FINISHED: return "finished";
    case idl::SERVICE_STATE_FAULT: return "fault";
    case idl::SERVICE_STATE_STOPPED: return "stopped";
  }
  return "unknown";
}

}  // namespace ptsurg::services
