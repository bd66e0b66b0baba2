# hrc-topic: list, echo, hz and pub on the cell's DDS topics (docs/cli.md).
# hrc_cli_support (options, exit codes, topic names, the JSON type registry) is shared with hrc-service.
find_package(nlohmann_json 3 REQUIRED)
add_library(hrc_cli_support STATIC src/cli_support.cpp src/type_registry.cpp)
target_include_directories(hrc_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrc_cli_support PUBLIC hrc::comm hrc::idl nlohmann_json::nlohmann_json PRIVATE hrc_warnings)

hrc_add_tool(hrc-topic
  SOURCES src/main.cpp src/topic_commands.cpp
  LINK hrc_cli_support hrc::comm hrc::idl)

if(HRC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
