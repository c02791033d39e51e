// ptsurg-plant: see services/plant/plant_service.hpp. The entry point is defined beside the
// service so that this file stays free of the heavy DDS headers.
namespace ptsurg::services {
int plant_main(int argc, char** argv);
}

int main(int argc, char** argv) { return ptsurg::services::plant_main(argc, argv); }
