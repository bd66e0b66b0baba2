# hrc_add_test(<name> SOURCES <files...> [LINK <targets...>] [LABELS <labels...>]
#              [ENVIRONMENT <K=V...>] [TIMEOUT <s>])
# Builds one gtest executable and registers it with CTest as a single test.
function(hrc_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LINK;LABELS;ENVIRONMENT" ${ARGN})
  if(NOT HRC_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINK} GTest::gtest GTest::gtest_main hrc_warnings)
  target_compile_definitions(${name} PRIVATE
    HRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HRC_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  if(ARG_ENVIRONMENT)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${ARG_ENVIRONMENT}")
  endif()
endfunction()
