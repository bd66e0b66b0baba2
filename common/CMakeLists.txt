# common/: the framework layer.
#   log/     hrc::log     structured logging (no DDS)
#   config/  hrc::config  YAML config + CLI overrides, validated once (no DDS)
#   ml/      hrc::ml      metrics and report helpers for learning components (no DDS)
#   comm/    hrc::comm    vendor-neutral DDS API; the only place that includes vendor headers
# Libraries without DDS are always built so that service cores and their tests build without it.
foreach(dir log config ml report launch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(HRC_BUILD_COMM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/comm/CMakeLists.txt)
  add_subdirectory(comm)
  add_subdirectory(service)   # service/  hrc::service  lifecycle, heartbeat, signals (needs comm)
endif()
