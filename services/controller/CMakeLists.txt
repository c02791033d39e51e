ptsurg_service(controller main.cpp controller_service.cpp)
