# services/collaboration: GhostAR collaboration model (DTW trigger detection + progress estimation).
# The core is pure C++ (Eigen, nlohmann_json, SQLite) and never includes DDS; the node lives elsewhere.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)

hrc_add_core(collaboration
  SOURCES
    src/core/result.cpp
    src/core/motion_clip.cpp
    src/core/pca_projection.cpp
    src/core/spring.cpp
    src/core/trigger_detector.cpp
    src/core/progress_estimator.cpp
    src/core/task_sequence.cpp
    src/core/collaboration_model.cpp
    src/core/authoring_fsm.cpp
    src/core/take_io.cpp
    src/core/task_json.cpp
    src/core/task_store.cpp
  LINK Eigen3::Eigen)
target_link_libraries(hrc_collaboration_core PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3)
