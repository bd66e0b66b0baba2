# hrc_add_core(<service> SOURCES <files...> [LINK <targets...>])
#   Pure core library of a service: target hrc_<service>_core, alias hrc::<service>_core.
#   It must never link hrc::comm (core logic builds and is tested without DDS).
function(hrc_add_core service)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  set(target hrc_${service}_core)
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(hrc::${service}_core ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${ARG_LINK} PRIVATE hrc_warnings)
endfunction()

# hrc_add_tool(<exe-name> SOURCES <files...> [LINK <targets...>])
#   A command-line program that tools/hrc dispatches to (bin/<exe-name>).
function(hrc_add_tool exe)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  add_executable(${exe} ${ARG_SOURCES})
  target_link_libraries(${exe} PRIVATE ${ARG_LINK} hrc_warnings)
  target_compile_definitions(${exe} PRIVATE HRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  install(TARGETS ${exe} RUNTIME DESTINATION bin)
endfunction()
