# ptsurg_pingpong: the raw Fast DDS round trip over the loop's transport and QoS
# (docs/performance.md, "The DDS loop"). Its two topic types (pingpong.idl) are
# generated with fastddsgen into the build tree, as idl/CMakeLists.txt does for
# the ptsurg topics; nothing generated is committed.
#
# pingpong.idl includes idl/stamp.idl: fastddsgen writes stamp.* beside the
# ping-pong code too, but only the headers are used from there; StepStamp's code
# is ptsurg::idl's (no symbol defined twice).

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(gen_sources ${gen_dir}/pingpong.cxx ${gen_dir}/pingpongPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${gen_sources} ${gen_dir}/pingpong.h ${gen_dir}/pingpongPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${PTSURG_FASTDDSGEN} -replace -d ${gen_dir} -I ${PROJECT_SOURCE_DIR}/idl
          ${CMAKE_CURRENT_SOURCE_DIR}/pingpong.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pingpong.idl ${PROJECT_SOURCE_DIR}/idl/stamp.idl
  COMMENT "fastddsgen: generating the ping-pong types from bench/dds/pingpong.idl"
  VERBATIM)

add_executable(ptsurg_pingpong ptsurg_pingpong.cpp ${gen_sources})
target_include_directories(ptsurg_pingpong PRIVATE ${gen_dir} ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_pingpong PRIVATE ptsurg::launcher ptsurg::services_common ptsurg_warnings)
# The generated code is not ours: no project warnings on it.
set_source_files_properties(${gen_sources} PROPERTIES COMPILE_OPTIONS "-w")
