# hrc-launch: process launcher and supervisor for a deployment (no DDS). Logic lives in hrc::launch.
find_package(fmt REQUIRED)
hrc_add_tool(hrc-launch
  SOURCES src/main.cpp src/supervisor.cpp src/child_process.cpp
  LINK hrc::launch fmt::fmt)

hrc_add_test(test_launch_e2e SOURCES tests/test_launch_e2e.cpp LINK hrc::launch TIMEOUT 60)
if(TARGET test_launch_e2e)
  add_dependencies(test_launch_e2e hrc-launch)
  target_compile_definitions(test_launch_e2e PRIVATE HRC_LAUNCH_EXE="$<TARGET_FILE:hrc-launch>")
endif()
