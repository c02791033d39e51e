# The plant's reconfigurable channels (pure, no DDS), shared with its unit test.
add_library(ptsurg_plant_channels STATIC channel_set.cpp)
add_library(ptsurg::plant_channels ALIAS ptsurg_plant_channels)
target_include_directories(ptsurg_plant_channels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_plant_channels PUBLIC ptsurg::core PRIVATE ptsurg_warnings)

ptsurg_service(plant main.cpp plant_service.cpp)
target_link_libraries(ptsurg-plant PRIVATE ptsurg::plant_channels)
