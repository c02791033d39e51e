ptsurg_service(supervisor main.cpp supervisor_service.cpp)
