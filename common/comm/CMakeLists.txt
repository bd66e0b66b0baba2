# hrc::comm: the vendor-neutral DDS API. Both vendors are linked; the vendor is chosen per process.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)

file(GLOB profile_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/dds/*.xml)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/profiles_embedded.cpp)
string(REPLACE ";" "|" profile_list "${profile_files}")
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded} "-DFILES=${profile_list}" -P ${PROJECT_SOURCE_DIR}/cmake/HrcEmbed.cmake
  DEPENDS ${profile_files} ${PROJECT_SOURCE_DIR}/cmake/HrcEmbed.cmake
  COMMENT "Embedding DDS profiles from deploy/dds" VERBATIM)

add_library(hrc_comm STATIC
  src/participant.cpp
  src/profiles.cpp
  src/discovery.cpp
  ${embedded}
  backends/fastdds/fastdds_backend.cpp
  backends/fastdds/fastdds_qos.cpp
  backends/fastdds/fastdds_type.cpp
  backends/cyclonedds/cyclone_backend.cpp
  backends/cyclonedds/cyclone_qos.cpp
  backends/cyclonedds/cyclone_sertype.cpp)
add_library(hrc::comm ALIAS hrc_comm)
target_include_directories(hrc_comm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/common/include>)
target_link_libraries(hrc_comm
  PUBLIC hrc::comm_types
  PRIVATE fastrtps fastcdr CycloneDDS::ddsc hrc_warnings)

add_subdirectory(tests)
if(HRC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
