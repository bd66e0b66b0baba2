add_executable(hrc_example_service example_service.cpp)
target_link_libraries(hrc_example_service PRIVATE hrc::service hrc_warnings)
hrc_add_test(test_service_node SOURCES test_service_node.cpp
  LINK hrc::service hrc_test_support LABELS dds TIMEOUT 180)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_service_node PRIVATE HRC_EXAMPLE_SERVICE="$<TARGET_FILE:hrc_example_service>")
  add_dependencies(test_service_node hrc_example_service)
endif()
