# force_torque: contact-primitive (PULL/PUSH/SHAKE/TWIST) classification from wrist F/T and joint efforts.
# Core library without DDS; libtorch is confined to src/core/contact/contact_model.cpp.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch /usr/share/cmake/Torch)
find_package(nlohmann_json 3 REQUIRED)

hrc_add_core(force_torque
  SOURCES
    src/core/contact/dataset.cpp
    src/core/contact/contact_model.cpp
    src/core/contact/contact_classifier.cpp
  LINK hrc::ml nlohmann_json::nlohmann_json)
target_include_directories(hrc_force_torque_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
# libtorch stays private: users of the core see only the pimpl headers.
target_link_libraries(hrc_force_torque_core PRIVATE ${TORCH_LIBRARIES})

hrc_add_tool(hrc-contact SOURCES src/tools/hrc_contact.cpp LINK hrc::force_torque_core)

hrc_add_test(test_contact_dataset SOURCES tests/test_dataset.cpp LINK hrc::force_torque_core)
hrc_add_test(test_contact_classifier SOURCES tests/test_contact_classifier.cpp LINK hrc::force_torque_core)
hrc_add_test(test_contact_model SOURCES tests/test_contact_model.cpp LINK hrc::force_torque_core TIMEOUT 120)

# The service: thin DDS node over the core (robot/wrench -> perception/contact_primitive).
if(TARGET hrc::comm)
  hrc_add_tool(hrc-force-torque SOURCES src/main.cpp src/force_torque_node.cpp
    LINK hrc::force_torque_core hrc::service)
  hrc_add_test(test_force_torque_service SOURCES tests/test_force_torque_service.cpp
    LINK hrc::force_torque_core hrc::service hrc_test_support LABELS dds TIMEOUT 120)
  if(HRC_BUILD_TESTS)
    target_compile_definitions(test_force_torque_service PRIVATE HRC_FORCE_TORQUE_BIN="$<TARGET_FILE:hrc-force-torque>")
    add_dependencies(test_force_torque_service hrc-force-torque)
  endif()
endif()
