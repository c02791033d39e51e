# ptsurg::core — the model, channels, time-base generator, observer, controllers
# and single-process simulator. Pure C++20 + Eigen: no DDS, no I/O, no clocks.
#
# One static library per area so that an area and its tests build on their own;
# ptsurg::core links them all.

function(ptsurg_core_area name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT A_SOURCES)
    return()
  endif()
  add_library(ptsurg_core_${name} STATIC ${A_SOURCES})
  target_include_directories(ptsurg_core_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(ptsurg_core_${name} PUBLIC Eigen3::Eigen ${A_DEPS} PRIVATE ptsurg_warnings)
  set_target_properties(ptsurg_core_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set_property(GLOBAL APPEND PROPERTY PTSURG_CORE_AREAS ptsurg_core_${name})
endfunction()

file(GLOB model_src CONFIGURE_DEPENDS model/*.cpp)
file(GLOB channels_src CONFIGURE_DEPENDS channels/*.cpp)
file(GLOB timebase_src CONFIGURE_DEPENDS timebase/*.cpp)
file(GLOB dnn_src CONFIGURE_DEPENDS controller/dnn.cpp)
file(GLOB controller_src CONFIGURE_DEPENDS controller/*.cpp)
list(FILTER controller_src EXCLUDE REGEX "/dnn\\.cpp$")
file(GLOB observer_src CONFIGURE_DEPENDS observer/*.cpp)
file(GLOB safety_src CONFIGURE_DEPENDS safety/*.cpp)
file(GLOB sim_src CONFIGURE_DEPENDS sim/*.cpp)
# core/loop (the loop's stages, docs/architecture.md) is built into the sim area:
# the stages run the plant of core/sim, and simulate() is their composition.
file(GLOB loop_src CONFIGURE_DEPENDS loop/*.cpp)

ptsurg_core_area(model SOURCES ${model_src})
ptsurg_core_area(channels SOURCES ${channels_src})
ptsurg_core_area(timebase SOURCES ${timebase_src})
ptsurg_core_area(dnn SOURCES ${dnn_src})
ptsurg_core_area(controller SOURCES ${controller_src}
  DEPS ptsurg_core_model ptsurg_core_timebase ptsurg_core_dnn)
ptsurg_core_area(observer SOURCES ${observer_src} DEPS ptsurg_core_model ptsurg_core_timebase)
ptsurg_core_area(safety SOURCES ${safety_src} DEPS ptsurg_core_model)
ptsurg_core_area(sim SOURCES ${sim_src} ${loop_src}
  DEPS ptsurg_core_model ptsurg_core_channels ptsurg_core_timebase ptsurg_core_dnn
       ptsurg_core_controller ptsurg_core_observer ptsurg_core_safety)

get_property(areas GLOBAL PROPERTY PTSURG_CORE_AREAS)
add_library(ptsurg_core INTERFACE)
add_library(ptsurg::core ALIAS ptsurg_core)
target_link_libraries(ptsurg_core INTERFACE ${areas})
