# hrc-topic tests: discovery across vendors, echo and pub as child processes (unique HRC_DOMAIN_ID per
# test process, default "localhost" profile).
hrc_add_test(test_cli_topic SOURCES test_cli_topic.cpp LINK hrc_cli_support hrc::comm hrc::idl hrc_test_support TIMEOUT 60)
if(TARGET test_cli_topic)
  add_dependencies(test_cli_topic hrc-topic)
  target_include_directories(test_cli_topic PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_cli_topic PRIVATE HRC_TOPIC_EXE="$<TARGET_FILE:hrc-topic>")
endif()
