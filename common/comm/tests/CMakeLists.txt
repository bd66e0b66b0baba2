# Tests of hrc::comm: unit tests, the conformance suite once per vendor, and the cross-process interop
# matrix and kill detection for every vendor pair. All DDS traffic stays on loopback (localhost profiles),
# each test on its own domain id.
add_library(hrc_test_support STATIC support/child_process.cpp support/domain_lease.cpp support/netns_pair.cpp)
target_include_directories(hrc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hrc_test_support PRIVATE hrc_warnings)

add_executable(hrc_interop_peer interop/interop_peer.cpp)
target_link_libraries(hrc_interop_peer PRIVATE hrc::comm hrc::idl hrc_warnings)

hrc_add_test(test_comm_writer_loss SOURCES unit/test_writer_loss.cpp)
hrc_add_test(test_comm_domain_lease SOURCES unit/test_domain_lease.cpp LINK hrc_test_support)
hrc_add_test(test_comm_qos_mapping SOURCES unit/test_qos_mapping.cpp
  LINK hrc::comm fastrtps fastcdr CycloneDDS::ddsc)

foreach(vendor fastdds cyclonedds)
  if(HRC_BUILD_TESTS)
    add_executable(test_comm_conformance_${vendor} conformance/test_conformance.cpp)
    target_link_libraries(test_comm_conformance_${vendor} PRIVATE hrc::comm hrc::idl hrc_test_support
      GTest::gtest GTest::gtest_main hrc_warnings)
    add_test(NAME test_comm_conformance_${vendor} COMMAND test_comm_conformance_${vendor})
    set_tests_properties(test_comm_conformance_${vendor} PROPERTIES
      ENVIRONMENT "HRC_DDS=${vendor};HRC_DDS_PROFILE=localhost" TIMEOUT 120 LABELS "dds;conformance")
  endif()
endforeach()

# Request/reply between participants of every vendor pair, in one process (both vendors are linked).
hrc_add_test(test_comm_request_reply SOURCES conformance/test_request_reply.cpp
  LINK hrc::comm hrc::idl hrc_test_support LABELS dds TIMEOUT 120)

if(HRC_BUILD_TESTS)
  foreach(t interop_matrix kill_detection)
    add_executable(test_comm_${t} interop/test_${t}.cpp)
    target_link_libraries(test_comm_${t} PRIVATE hrc::comm hrc_test_support GTest::gtest GTest::gtest_main hrc_warnings)
    target_compile_definitions(test_comm_${t} PRIVATE HRC_INTEROP_PEER="$<TARGET_FILE:hrc_interop_peer>")
    add_dependencies(test_comm_${t} hrc_interop_peer)
    foreach(pair fastdds_to_cyclonedds cyclonedds_to_fastdds fastdds_to_fastdds cyclonedds_to_cyclonedds)
      add_test(NAME test_comm_${t}_${pair} COMMAND test_comm_${t} --gtest_filter=*/*.*/${pair})
      set_tests_properties(test_comm_${t}_${pair} PROPERTIES TIMEOUT 240 LABELS "dds;interop")
    endforeach()
  endforeach()
endif()
