# services/collaboration: GhostAR collaboration model (DTW trigger detection + progress estimation).
# The core is pure C++ (Eigen, nlohmann_json, SQLite, libpqxx) and never includes DDS; the node lives elsewhere.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx libpq)

hrc_add_core(collaboration
  SOURCES
    src/core/result.cpp
    src/core/motion_clip.cpp
    src/core/pca_projection.cpp
    src/core/performance_locator.cpp
    src/core/spring.cpp
    src/core/score_baseline.cpp
    src/core/trigger_detector.cpp
    src/core/progress_estimator.cpp
    src/core/task_sequence.cpp
    src/core/collaboration_model.cpp
    src/core/trigger_score_sampler.cpp
    src/core/authoring_fsm.cpp
    src/core/authoring_args.cpp
    src/core/take_io.cpp
    src/core/take_authoring.cpp
    src/core/take_recorder.cpp
    src/core/background_eval.cpp
    src/core/task_json.cpp
    src/core/task_store.cpp
    src/core/recording_draft.cpp
    src/core/store/location.cpp
    src/core/store/sqlite_connection.cpp
    src/core/store/postgres_connection.cpp
    src/core/store/store_writer.cpp
    src/core/store/instance_lock.cpp
    src/core/take_generator.cpp
    src/core/tracking_dropouts.cpp
    src/core/eval_metrics.cpp
    src/core/msrc12.cpp
    src/core/msrc12_library.cpp
    src/core/msrc12_candidates.cpp
  LINK Eigen3::Eigen)
target_link_libraries(hrc_collaboration_core PUBLIC nlohmann_json::nlohmann_json PRIVATE SQLite::SQLite3 PkgConfig::PQXX)

# The learned motion representation (src/learned/): libtorch is confined to motion_embedding.cpp,
# and only the evaluation tool links it; the core sees core/feature_map.hpp.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch /usr/share/cmake/Torch)
add_library(hrc_collaboration_learned STATIC src/learned/motion_embedding.cpp)
target_include_directories(hrc_collaboration_learned PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrc_collaboration_learned PUBLIC hrc::collaboration_core PRIVATE ${TORCH_LIBRARIES} hrc_warnings)

hrc_add_test(test_collab_embedding SOURCES tests/test_collab_embedding.cpp LINK hrc_collaboration_learned TIMEOUT 120)

hrc_add_tool(hrc-collab
  SOURCES
    src/tools/main.cpp
    src/tools/cli_common.cpp
    src/tools/cmd_eval.cpp
    src/tools/cmd_msrc12.cpp
    src/tools/msrc12_fold.cpp
    src/tools/msrc12_report.cpp
    src/tools/cmd_tasks.cpp
    src/tools/cmd_background.cpp
  LINK hrc::collaboration_core hrc_collaboration_learned)
# The task store's command alone (hrc collab tasks): no libtorch to load at start.
hrc_add_tool(hrc-collab-tasks SOURCES src/tools/tasks_main.cpp src/tools/cmd_tasks.cpp src/tools/cli_common.cpp
  LINK hrc::collaboration_core)

foreach(t dtw detection acceptance rearm authoring authoring_args persistence store instance_lock msrc12 teach tracking recorder background)
  hrc_add_test(test_collab_${t} SOURCES tests/test_collab_${t}.cpp LINK hrc::collaboration_core TIMEOUT 120)
endforeach()

# The evaluation tool as a user runs it.
hrc_add_test(test_collab_cli SOURCES tests/test_collab_cli.cpp LINK hrc::collaboration_core TIMEOUT 120)
if(HRC_BUILD_TESTS)
  target_compile_definitions(test_collab_cli PRIVATE HRC_COLLAB_TOOL="$<TARGET_FILE:hrc-collab>"
                                                     HRC_COLLAB_TASKS_TOOL="$<TARGET_FILE:hrc-collab-tasks>")
  add_dependencies(test_collab_cli hrc-collab hrc-collab-tasks)
endif()

# The store shared by two simulated machines (network namespaces; needs root and iproute2).
if(TARGET hrc_test_support)
  hrc_add_test(test_collab_store_multihost SOURCES tests/test_collab_store_multihost.cpp
    LINK hrc::collaboration_core hrc_test_support LABELS multihost TIMEOUT 120)
  if(HRC_BUILD_TESTS)
    target_compile_definitions(test_collab_store_multihost PRIVATE HRC_COLLAB_TOOL="$<TARGET_FILE:hrc-collab>")
    add_dependencies(test_collab_store_multihost hrc-collab)
  endif()
endif()

# Service configuration of the core's parameters (src/model_config.cpp), testable without DDS.
add_library(hrc_collaboration_config STATIC src/model_config.cpp)
target_include_directories(hrc_collaboration_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrc_collaboration_config PUBLIC hrc::collaboration_core hrc::config PRIVATE hrc_warnings)
hrc_add_test(test_collab_config SOURCES tests/test_collab_config.cpp LINK hrc_collaboration_config TIMEOUT 60)

if(HRC_BUILD_BENCHMARKS)
  add_executable(bench_collab_update bench/bench_collab_update.cpp)
  target_link_libraries(bench_collab_update PRIVATE hrc::collaboration_core hrc_warnings)
  # The store's cost on the frame path, before and after the writer thread (uses the tests' fixtures).
  find_package(GTest REQUIRED)
  add_executable(bench_collab_store bench/bench_collab_store.cpp)
  target_include_directories(bench_collab_store PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(bench_collab_store PRIVATE hrc::collaboration_core GTest::gtest hrc_warnings)
endif()

# The DDS service (README "The service"): a thin adapter over the core.
if(TARGET hrc::comm)
  hrc_add_tool(hrc-collaboration SOURCES src/main.cpp src/collaboration_node.cpp
    LINK hrc::collaboration_core hrc_collaboration_config hrc::service)
  # hrc collab cmd: one authoring command from a shell, and its answer; hrc collab watch: the events.
  hrc_add_tool(hrc-collab-cmd SOURCES src/client/collab_cmd.cpp LINK hrc_cli_support hrc::comm hrc::idl)
  hrc_add_tool(hrc-collab-watch SOURCES src/client/collab_watch.cpp LINK hrc_cli_support hrc::comm hrc::idl)
  # hrc collab record: the tracker's frames into a take CSV (the core's TakeRecorder).
  hrc_add_tool(hrc-collab-record SOURCES src/client/collab_record.cpp
    LINK hrc_cli_support hrc::comm hrc::idl hrc::collaboration_core)
  hrc_add_test(test_collab_service SOURCES tests/test_collab_service.cpp
    LINK hrc::service hrc_test_support hrc::idl hrc::collaboration_core LABELS dds TIMEOUT 300)
  if(HRC_BUILD_TESTS)
    target_compile_definitions(test_collab_service PRIVATE HRC_COLLAB_SERVICE="$<TARGET_FILE:hrc-collaboration>"
                                                           HRC_COLLAB_CMD="$<TARGET_FILE:hrc-collab-cmd>"
                                                           HRC_COLLAB_WATCH="$<TARGET_FILE:hrc-collab-watch>"
                                                           HRC_COLLAB_RECORD="$<TARGET_FILE:hrc-collab-record>")
    add_dependencies(test_collab_service hrc-collaboration hrc-collab-cmd hrc-collab-watch hrc-collab-record)
    if(TARGET test_collab_store_multihost)  # the service as the lock holder on a host that vanishes
      target_compile_definitions(test_collab_store_multihost PRIVATE HRC_COLLAB_SERVICE="$<TARGET_FILE:hrc-collaboration>")
      add_dependencies(test_collab_store_multihost hrc-collaboration)
    endif()
  endif()
endif()
