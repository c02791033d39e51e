ptsurg_service(plant main.cpp plant_service.cpp)
