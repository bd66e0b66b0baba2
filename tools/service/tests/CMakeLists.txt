# hrc-service tests: the LOST rule (pure) and `status --watch --json` against a heartbeat the test publishes.
hrc_add_test(test_cli_service SOURCES test_cli_service.cpp
             LINK hrc_service_monitor hrc_cli_support hrc::comm hrc::idl hrc_test_support TIMEOUT 60)
if(TARGET test_cli_service)
  add_dependencies(test_cli_service hrc-service)
  target_include_directories(test_cli_service PRIVATE ${PROJECT_SOURCE_DIR}/tools/topic/tests)
  target_compile_definitions(test_cli_service PRIVATE HRC_SERVICE_EXE="$<TARGET_FILE:hrc-service>")
endif()
