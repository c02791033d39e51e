ptsurg_service(estimator main.cpp estimator_service.cpp)
