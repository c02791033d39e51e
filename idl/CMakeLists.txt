# ptsurg::idl — the DDS topic types (one IDL file per concern), generated with
# fastddsgen at build time into the build tree. Nothing generated is committed.
#
# Consumers include "idl/<name>.h" and "idl/<name>PubSubTypes.h".

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(PTSURG_FASTDDSGEN fastddsgen)
if(NOT PTSURG_FASTDDSGEN)
  message(FATAL_ERROR "fastddsgen not found: run deploy/install.sh, or configure with -DPTSURG_WITH_DDS=OFF")
endif()

set(PTSURG_IDL_NAMES stamp measurement estimate command reference ground_truth fault heartbeat alarm safety tap)

set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(gen_dir ${gen_root}/idl)
set(idl_files)
set(gen_sources)
set(gen_headers)
foreach(name ${PTSURG_IDL_NAMES})
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND gen_sources ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.cxx)
  list(APPEND gen_headers ${gen_dir}/${name}.h ${gen_dir}/${name}PubSubTypes.h)
endforeach()

# One invocation for all files: fastddsgen also writes the code of every file an
# IDL file includes (stamp.idl), so per-file commands would write the same outputs.
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${PTSURG_FASTDDSGEN} -replace -d ${gen_dir} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_files}
  DEPENDS ${idl_files}
  COMMENT "fastddsgen: generating the ptsurg topic types from idl/*.idl"
  VERBATIM)

add_library(ptsurg_idl STATIC ${gen_sources} ${gen_headers})
add_library(ptsurg::idl ALIAS ptsurg_idl)
target_include_directories(ptsurg_idl PUBLIC ${gen_root})
target_link_libraries(ptsurg_idl PUBLIC fastrtps fastcdr)
set_target_properties(ptsurg_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
