# idl/: the cell's message types. See docs/idl.md.
#   hrc::idl          our generated C++ structs + XCDR1 type support (tools/idlgen), used by every service
#   hrc_idl_fastdds   fastddsgen classes (raw-vendor baselines, wire tests), only if Fast DDS is installed
#   hrc_idl_cyclone   idlc C types (raw-vendor baselines), only if Cyclone DDS is installed
set(HRC_IDL_FILES
  common.idl
  perception.idl
  collaboration.idl
  planning.idl
  robot.idl
  system.idl
  bench.idl)
list(TRANSFORM HRC_IDL_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

hrc_idl_generate(TARGET hrc_idl FILES ${HRC_IDL_FILES})
add_library(hrc::idl ALIAS hrc_idl)

hrc_vendor_types(FASTDDS_TARGET hrc_idl_fastdds CYCLONE_TARGET hrc_idl_cyclone FILES ${HRC_IDL_FILES})

if(HRC_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
