// ptsurg-estimator: see services/estimator/estimator_service.hpp. The entry point is defined beside the
// service so that this file stays free of the heavy DDS headers.
namespace ptsurg::services {
int estimator_main(int argc, char** argv);
}

int main(int argc, char** argv) { return ptsurg::services::estimator_main(argc, argv); }
