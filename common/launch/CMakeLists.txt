# hrc::launch: the pure part of `hrc launch` (deployment file, restart policy, plan, state file).
# No DDS, no processes: tools/launch/ (hrc-launch) does the fork/exec and signal handling.
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(hrc_launch STATIC
  src/deployment.cpp
  src/restart_policy.cpp
  src/plan.cpp
  src/state_file.cpp
  src/container_lock.cpp)
add_library(hrc::launch ALIAS hrc_launch)
target_include_directories(hrc_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrc_launch PRIVATE yaml-cpp fmt::fmt nlohmann_json::nlohmann_json hrc_warnings)

hrc_add_test(test_launch_deployment SOURCES tests/test_deployment.cpp LINK hrc::launch)
hrc_add_test(test_launch_restart_policy SOURCES tests/test_restart_policy.cpp LINK hrc::launch)
hrc_add_test(test_launch_plan SOURCES tests/test_plan.cpp LINK hrc::launch)
hrc_add_test(test_launch_container_lock SOURCES tests/test_container_lock.cpp LINK hrc::launch)
