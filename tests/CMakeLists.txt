# Cross-service tests: multi-host (network namespaces made by the test itself).
hrc_add_test(test_multihost SOURCES multihost/test_multihost.cpp LINK hrc_test_support LABELS "dds;multihost" TIMEOUT 300)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_multihost PRIVATE HRC_INTEROP_PEER="$<TARGET_FILE:hrc_interop_peer>")
  add_dependencies(test_multihost hrc_interop_peer)
endif()
hrc_add_test(test_launch_restart SOURCES launch/test_launch_restart.cpp
  LINK hrc::comm hrc::idl hrc_test_support LABELS "dds;launch" TIMEOUT 180)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_launch_restart PRIVATE
    HRC_LAUNCH="$<TARGET_FILE:hrc-launch>" HRC_EXAMPLE_SERVICE="$<TARGET_FILE:hrc_example_service>")
  add_dependencies(test_launch_restart hrc-launch hrc_example_service)
endif()
