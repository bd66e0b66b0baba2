# hrc::service: the base of every service process (lifecycle, config, heartbeat, signals).
add_library(hrc_service STATIC src/service_node.cpp src/runner.cpp)
add_library(hrc::service ALIAS hrc_service)
target_include_directories(hrc_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrc_service PUBLIC hrc::comm hrc::config hrc::log hrc::idl PRIVATE hrc_warnings)
add_subdirectory(tests)
