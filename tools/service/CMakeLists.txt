# hrc-service: services of the cell from system/heartbeat and system/health (docs/cli.md).
# Uses hrc_cli_support from tools/topic.
add_library(hrc_service_monitor STATIC src/service_monitor.cpp)
target_include_directories(hrc_service_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrc_service_monitor PUBLIC hrc::comm hrc::idl nlohmann_json::nlohmann_json PRIVATE hrc::log hrc_warnings)

hrc_add_tool(hrc-service
  SOURCES src/main.cpp
  LINK hrc_service_monitor hrc_cli_support hrc::comm hrc::idl)

if(HRC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
