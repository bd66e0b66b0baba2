# DDS ping/pong benchmark: hrc::comm against the raw vendor APIs (docs/benchmarks.md).
#   bench_dds_pingpong                hrc::comm (vendor per process: HRC_DDS)
#   bench_dds_pingpong_raw_fastdds    Fast DDS + fastddsgen types (hrc_idl_fastdds)
#   bench_dds_pingpong_raw_cyclone    Cyclone DDS + idlc types (hrc_idl_cyclone)
#   bench_dds                         driver (run_bench.py): every pair and size, one JSON document
# The raw programs never link hrc::idl: fastddsgen's classes have the same C++ names as ours (ODR).
add_executable(bench_dds_pingpong pingpong_hrc.cpp)
target_link_libraries(bench_dds_pingpong PRIVATE hrc::comm hrc::idl hrc_warnings)

set(bench_programs bench_dds_pingpong)
if(TARGET hrc_idl_fastdds)
  add_executable(bench_dds_pingpong_raw_fastdds pingpong_raw_fastdds.cpp)
  target_link_libraries(bench_dds_pingpong_raw_fastdds PRIVATE hrc_idl_fastdds fastrtps fastcdr)
  list(APPEND bench_programs bench_dds_pingpong_raw_fastdds)
endif()
if(TARGET hrc_idl_cyclone)
  add_executable(bench_dds_pingpong_raw_cyclone pingpong_raw_cyclone.cpp)
  target_link_libraries(bench_dds_pingpong_raw_cyclone PRIVATE hrc_idl_cyclone CycloneDDS::ddsc)
  list(APPEND bench_programs bench_dds_pingpong_raw_cyclone)
endif()

# bench_dds: the driver, with the program directory and the repository's localhost profiles baked in.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(HRC_BENCH_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.py)
set(HRC_BENCH_BIN_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(HRC_BENCH_PROFILE_DIR ${PROJECT_SOURCE_DIR}/deploy/dds)
configure_file(bench_dds.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/bench_dds @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
add_custom_target(bench_dds ALL DEPENDS ${bench_programs})

# Smoke test: the driver runs and prints valid JSON with all four pairs and non-zero figures (no timing goals).
if(NOT HRC_BUILD_TESTS)
  enable_testing()  # so that `ctest --test-dir <build>/common/comm/bench` works without the gtest suite
endif()
add_test(NAME test_bench_smoke
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_smoke.py
                 ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/bench_dds)
set_tests_properties(test_bench_smoke PROPERTIES LABELS "bench" TIMEOUT 120)
