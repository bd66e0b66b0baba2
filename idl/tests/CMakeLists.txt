# Tests of the CDR runtime, the generated type support and the generator itself.
hrc_add_test(test_idl_cdr SOURCES test_cdr.cpp LINK hrc::comm_types)
hrc_add_test(test_idl_types SOURCES test_types.cpp LINK hrc::idl)

# Independent wire check against fastddsgen + Fast DDS. fastddsgen's classes carry the same C++ names as
# ours, so its sources are compiled a second time here with every IDL module renamed (hrc_x ->
# fastgen_hrc_x) into a side library that the test reaches only through wire_values.hpp.
if(TARGET hrc_idl_fastdds AND HRC_BUILD_TESTS)
  get_target_property(fast_sources hrc_idl_fastdds SOURCES)
  get_target_property(fast_dir hrc_idl_fastdds HRC_VENDOR_DIR)
  add_library(test_idl_fastdds_side STATIC fastdds_side.cpp ${fast_sources})
  set_source_files_properties(${fast_sources} PROPERTIES GENERATED TRUE)
  add_dependencies(test_idl_fastdds_side hrc_idl_fastdds)
  get_target_property(hrc_gen_dir hrc_idl HRC_IDL_GEN_DIR)
  add_dependencies(test_idl_fastdds_side hrc_idl)
  target_include_directories(test_idl_fastdds_side PRIVATE ${fast_dir} ${hrc_gen_dir} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_idl_fastdds_side PRIVATE fastrtps fastcdr)
  foreach(module hrc_common hrc_perception hrc_collaboration hrc_planning hrc_robot hrc_system hrc_bench)
    target_compile_definitions(test_idl_fastdds_side PRIVATE ${module}=fastgen_${module})
  endforeach()
  target_compile_options(test_idl_fastdds_side PRIVATE -w)
  hrc_add_test(test_idl_fastdds_wire SOURCES test_fastdds_wire.cpp LINK hrc::idl test_idl_fastdds_side)
endif()

# Cyclone's own XCDR1 decoder (idlc type ops) must accept our bytes and re-encode them identically.
if(TARGET hrc_idl_cyclone AND HRC_BUILD_TESTS)
  hrc_add_test(test_idl_cyclone_wire SOURCES test_cyclone_wire.cpp LINK hrc::idl hrc_idl_cyclone CycloneDDS::ddsc)
endif()

add_test(NAME test_idlgen_errors
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/idlgen/test_hrc_idlgen.py)

# JSON conversions generated next to the type support (X_json.hpp): round trips and error messages.
hrc_add_test(test_idl_json SOURCES test_json.cpp LINK hrc::idl)
