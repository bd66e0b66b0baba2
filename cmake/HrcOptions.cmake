# Project-wide options and compiler settings.
include(FeatureSummary)

option(HRC_BUILD_TESTS "Build the gtest/CTest suite" ${PROJECT_IS_TOP_LEVEL})
option(HRC_BUILD_COMM "Build the DDS layer (idl/, common/) and the service nodes" ON)
option(HRC_BUILD_BENCHMARKS "Build the benchmark executables" ON)
option(HRC_WERROR "Treat warnings as errors" OFF)
option(HRC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
add_feature_info(tests HRC_BUILD_TESTS "gtest/CTest suite")
add_feature_info(comm HRC_BUILD_COMM "DDS layer over Fast DDS and Cyclone DDS")
add_feature_info(benchmarks HRC_BUILD_BENCHMARKS "benchmark executables (JSON output)")
add_feature_info(werror HRC_WERROR "warnings are errors")
add_feature_info(sanitize HRC_SANITIZE "ASan + UBSan")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings for our own targets only (generated vendor code is compiled without them).
add_library(hrc_warnings INTERFACE)
target_compile_options(hrc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  $<$<BOOL:${HRC_WERROR}>:-Werror>)

if(HRC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
