# IDL code generation.
#
# hrc::comm_types   INTERFACE target exporting common/include (hrc/comm/cdr.hpp, hrc/comm/type_support.hpp).
#
# hrc_idl_generate(TARGET <tgt> FILES <idl...> [INCLUDE_DIRS <dir...>] [LINK <targets...>])
#   Runs tools/idlgen/hrc_idlgen.py on FILES and builds a STATIC library <tgt> from the generated
#   ${CMAKE_CURRENT_BINARY_DIR}/gen/hrc_idl/{X.hpp,X.cpp,X_samples.hpp,X_samples.cpp,X_json.hpp,X_json.cpp,
#   all_types.hpp,all_json.hpp,...}. The JSON conversions need nlohmann_json (linked PUBLIC).
#   Consumers include "hrc_idl/X.hpp". Regenerated when an IDL file or the generator changes.
#   LINK: other hrc_idl_generate targets whose IDL files are #included.
#
# hrc_vendor_types(FASTDDS_TARGET <a> CYCLONE_TARGET <b> FILES <idl...>)
#   fastddsgen (-cs -replace, no -typeobject) and idlc (DEFAULT_EXTENSIBILITY final) libraries for raw-vendor
#   baselines and wire-compatibility tests. A target is only created when its vendor package is found;
#   test with if(TARGET <a>).

find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(nlohmann_json 3 REQUIRED)  # the generated X_json.hpp/.cpp (to_json_value / from_json_value)

get_filename_component(HRC_IDLGEN ${CMAKE_CURRENT_LIST_DIR}/../tools/idlgen/hrc_idlgen.py ABSOLUTE)
set(HRC_IDLGEN ${HRC_IDLGEN} CACHE INTERNAL "hrc IDL generator")

if(NOT TARGET hrc_comm_types)
  add_library(hrc_comm_types INTERFACE)
  add_library(hrc::comm_types ALIAS hrc_comm_types)
  target_include_directories(hrc_comm_types INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/../common/include> $<INSTALL_INTERFACE:include>)
  target_compile_features(hrc_comm_types INTERFACE cxx_std_20)
endif()

function(hrc_idl_generate)
  cmake_parse_arguments(ARG "" "TARGET" "FILES;INCLUDE_DIRS;LINK" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_FILES)
    message(FATAL_ERROR "hrc_idl_generate: TARGET and FILES are required")
  endif()
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(outputs ${gen_dir}/hrc_idl/all_types.hpp ${gen_dir}/hrc_idl/all_samples.hpp ${gen_dir}/hrc_idl/samples.hpp
              ${gen_dir}/hrc_idl/type_list.hpp ${gen_dir}/hrc_idl/all_json.hpp ${gen_dir}/hrc_idl/json_base.hpp)
  set(sources)
  set(abs_files)
  set(inc_args)
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND inc_args -I ${dir})
  endforeach()
  foreach(idl IN LISTS ARG_FILES)
    get_filename_component(abs ${idl} ABSOLUTE)
    get_filename_component(stem ${idl} NAME_WE)
    list(APPEND abs_files ${abs})
    list(APPEND outputs ${gen_dir}/hrc_idl/${stem}.hpp ${gen_dir}/hrc_idl/${stem}.cpp
                        ${gen_dir}/hrc_idl/${stem}_samples.hpp ${gen_dir}/hrc_idl/${stem}_samples.cpp
                        ${gen_dir}/hrc_idl/${stem}_json.hpp ${gen_dir}/hrc_idl/${stem}_json.cpp)
    list(APPEND sources ${gen_dir}/hrc_idl/${stem}.cpp ${gen_dir}/hrc_idl/${stem}_samples.cpp
                        ${gen_dir}/hrc_idl/${stem}_json.cpp)
  endforeach()
  # Included IDL files from INCLUDE_DIRS are dependencies too.
  set(extra_deps)
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    file(GLOB found ${dir}/*.idl)
    list(APPEND extra_deps ${found})
  endforeach()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${Python3_EXECUTABLE} ${HRC_IDLGEN} --out-dir ${gen_dir} --all-types ${inc_args} ${abs_files}
    DEPENDS ${abs_files} ${extra_deps} ${HRC_IDLGEN}
    COMMENT "hrc_idlgen: generating C++ type support for ${ARG_TARGET}"
    VERBATIM)
  add_library(${ARG_TARGET} STATIC ${sources} ${outputs})
  target_include_directories(${ARG_TARGET} PUBLIC $<BUILD_INTERFACE:${gen_dir}>)
  target_link_libraries(${ARG_TARGET} PUBLIC hrc::comm_types nlohmann_json::nlohmann_json ${ARG_LINK}
                                      PRIVATE hrc_warnings)
  target_compile_features(${ARG_TARGET} PUBLIC cxx_std_20)
  set_target_properties(${ARG_TARGET} PROPERTIES HRC_IDL_FILES "${abs_files}" HRC_IDL_GEN_DIR "${gen_dir}")
endfunction()

function(hrc_vendor_types)
  cmake_parse_arguments(ARG "" "FASTDDS_TARGET;CYCLONE_TARGET" "FILES;INCLUDE_DIRS" ${ARGN})
  set(abs_files)
  foreach(idl IN LISTS ARG_FILES)
    get_filename_component(abs ${idl} ABSOLUTE)
    list(APPEND abs_files ${abs})
  endforeach()

  # ---- Fast DDS (fastddsgen 2.3.0 + Fast DDS 2.9.1 / Fast CDR 1.0)
  if(ARG_FASTDDS_TARGET)
    find_program(HRC_FASTDDSGEN fastddsgen)
    find_package(fastcdr QUIET)
    find_package(fastrtps QUIET)
    if(HRC_FASTDDSGEN AND fastcdr_FOUND AND fastrtps_FOUND)
      set(fast_dir ${CMAKE_CURRENT_BINARY_DIR}/vendor/fastdds)
      set(fast_sources)
      set(fast_outputs)
      set(inc_args)
      foreach(dir IN LISTS ARG_INCLUDE_DIRS)
        list(APPEND inc_args -I ${dir})
      endforeach()
      foreach(abs IN LISTS abs_files)
        get_filename_component(stem ${abs} NAME_WE)
        get_filename_component(idl_dir ${abs} DIRECTORY)
        set(outs ${fast_dir}/${stem}.cxx ${fast_dir}/${stem}PubSubTypes.cxx
                 ${fast_dir}/${stem}.h ${fast_dir}/${stem}PubSubTypes.h)
        add_custom_command(
          OUTPUT ${outs}
          COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
          COMMAND ${HRC_FASTDDSGEN} -cs -replace -I ${idl_dir} ${inc_args} -d ${fast_dir} ${abs}
          DEPENDS ${abs_files}
          COMMENT "fastddsgen ${stem}.idl"
          VERBATIM)
        list(APPEND fast_sources ${fast_dir}/${stem}.cxx ${fast_dir}/${stem}PubSubTypes.cxx)
        list(APPEND fast_outputs ${outs})
      endforeach()
      add_library(${ARG_FASTDDS_TARGET} STATIC ${fast_sources})
      target_include_directories(${ARG_FASTDDS_TARGET} PUBLIC ${fast_dir})
      target_link_libraries(${ARG_FASTDDS_TARGET} PUBLIC fastrtps fastcdr)
      # Vendor code: no project warnings.
      target_compile_options(${ARG_FASTDDS_TARGET} PRIVATE -w)
      set_target_properties(${ARG_FASTDDS_TARGET} PROPERTIES HRC_VENDOR_DIR "${fast_dir}")
      message(STATUS "hrc_vendor_types: ${ARG_FASTDDS_TARGET} (fastddsgen ${HRC_FASTDDSGEN})")
    else()
      message(STATUS "hrc_vendor_types: fastddsgen/Fast DDS not found, ${ARG_FASTDDS_TARGET} not built")
    endif()
  endif()

  # ---- Cyclone DDS (idlc 0.10.2, C types)
  if(ARG_CYCLONE_TARGET)
    find_package(CycloneDDS QUIET)
    if(CycloneDDS_FOUND AND COMMAND idlc_generate)
      # idlc writes <stem>.c/.h into CMAKE_CURRENT_BINARY_DIR (an INTERFACE target carrying the sources).
      # Do not link it together with the Fast DDS target in one executable: both emit <stem>.h.
      set(idl_dirs)
      foreach(abs IN LISTS abs_files)
        get_filename_component(idl_dir ${abs} DIRECTORY)
        list(APPEND idl_dirs ${idl_dir})
      endforeach()
      list(REMOVE_DUPLICATES idl_dirs)
      idlc_generate(TARGET ${ARG_CYCLONE_TARGET} FILES ${abs_files} DEFAULT_EXTENSIBILITY final
                    INCLUDES ${idl_dirs} ${ARG_INCLUDE_DIRS})
      target_link_libraries(${ARG_CYCLONE_TARGET} INTERFACE CycloneDDS::ddsc)
      message(STATUS "hrc_vendor_types: ${ARG_CYCLONE_TARGET} (idlc)")
    else()
      message(STATUS "hrc_vendor_types: Cyclone DDS/idlc not found, ${ARG_CYCLONE_TARGET} not built")
    endif()
  endif()
endfunction()
