// ptsurg-controller: see services/controller/controller_service.hpp. The entry point is defined beside the
// service so that this file stays free of the heavy DDS headers.
namespace ptsurg::services {
int controller_main(int argc, char** argv);
}

int main(int argc, char** argv) { return ptsurg::services::controller_main(argc, argv); }
