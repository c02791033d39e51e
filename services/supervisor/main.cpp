// ptsurg-supervisor: see services/supervisor/supervisor_service.hpp. The entry point is defined beside the
// service so that this file stays free of the heavy DDS headers.
namespace ptsurg::services {
int supervisor_main(int argc, char** argv);
}

int main(int argc, char** argv) { return ptsurg::services::supervisor_main(argc, argv); }
