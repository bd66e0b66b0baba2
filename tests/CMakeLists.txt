# Cross-service tests: multi-host (network namespaces made by the test itself).
hrc_add_test(test_multihost SOURCES multihost/test_multihost.cpp LINK hrc_test_support LABELS "dds;multihost" TIMEOUT 300)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_multihost PRIVATE HRC_INTEROP_PEER="$<TARGET_FILE:hrc_interop_peer>"
                                                   HRC_EXAMPLE_SERVICE="$<TARGET_FILE:hrc_example_service>"
                                                   HRC_LAUNCH="$<TARGET_FILE:hrc-launch>")
  add_dependencies(test_multihost hrc_interop_peer hrc_example_service hrc-launch)
endif()
hrc_add_test(test_launch_restart SOURCES launch/test_launch_restart.cpp
  LINK hrc::comm hrc::idl hrc_test_support LABELS "dds;launch" TIMEOUT 180)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_launch_restart PRIVATE
    HRC_LAUNCH="$<TARGET_FILE:hrc-launch>" HRC_EXAMPLE_SERVICE="$<TARGET_FILE:hrc_example_service>")
  add_dependencies(test_launch_restart hrc-launch hrc_example_service)
endif()
# A cell in containers (podman, compose/): builds or finds the runtime image, needs root + podman.
hrc_add_test(test_containers SOURCES containers/test_containers.cpp
  LINK hrc::comm hrc::idl hrc_test_support LABELS "dds;containers" TIMEOUT 600)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_containers PRIVATE
    HRC_LAUNCH="$<TARGET_FILE:hrc-launch>" HRC_BIN_DIR="$<TARGET_FILE_DIR:hrc-mocap>")
  add_dependencies(test_containers hrc-launch hrc-mocap hrc-collaboration hrc-service hrc-topic)
  # HRC_SKIP_CONTAINERS=1 shows as "Skipped" in CTest, not as a pass.
  set_tests_properties(test_containers PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
