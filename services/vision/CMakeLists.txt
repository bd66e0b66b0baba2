# vision: learning-based hand abilities over MediaPipe landmarks (no DDS here).
#   hoi/      grasped-object anticipation (21 hand keypoints -> held object, logit thresholds)
#   gesture/  hand gestures A/F/L/Y/NONE, pose-based detection constraints, Algorithm 1 filter
# libtorch is confined to src/core/landmark_net.cpp.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch /usr/share/cmake/Torch)
find_package(nlohmann_json 3 REQUIRED)

set(HRC_VISION_GESTURE_SOURCES)
foreach(src gesture_filter.cpp hand_constraints.cpp gesture_synth.cpp gesture_classifier.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/gesture/${src})
    list(APPEND HRC_VISION_GESTURE_SOURCES src/core/gesture/${src})
  endif()
endforeach()

hrc_add_core(vision
  SOURCES
    src/core/landmark_net.cpp
    src/core/hand_frame.cpp
    src/core/hand_augment.cpp
    src/core/input_norm.cpp
    src/core/calibration.cpp
    src/core/hoi/hand_preprocess.cpp
    src/core/hoi/grasp_dataset.cpp
    src/core/hoi/grasp_classifier.cpp
    src/core/hoi/grasp_stream.cpp
    src/core/hoi/grasp_calibration.cpp
    ${HRC_VISION_GESTURE_SOURCES}
  LINK hrc::ml nlohmann_json::nlohmann_json)
target_include_directories(hrc_vision_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
target_link_libraries(hrc_vision_core PRIVATE ${TORCH_LIBRARIES})

hrc_add_tool(hrc-hoi SOURCES src/tools/hrc_hoi.cpp LINK hrc::vision_core)

hrc_add_test(test_hoi_preprocess SOURCES tests/test_hoi_preprocess.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_model SOURCES tests/test_hoi_model.cpp LINK hrc::vision_core TIMEOUT 120)
hrc_add_test(test_hoi_hand_frame SOURCES tests/test_hoi_hand_frame.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_augment SOURCES tests/test_hoi_augment.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_ensemble SOURCES tests/test_hoi_ensemble.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_stream SOURCES tests/test_hoi_stream.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_calibration SOURCES tests/test_hoi_calibration.cpp LINK hrc::vision_core)
hrc_add_test(test_hoi_input_norm SOURCES tests/test_hoi_input_norm.cpp LINK hrc::vision_core)
foreach(t test_hoi_stream test_hoi_calibration test_hoi_input_norm)  # also check hrc-hoi's option errors and --help
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE HRC_HOI_BIN="$<TARGET_FILE:hrc-hoi>")
    add_dependencies(${t} hrc-hoi)
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/tools/hrc_gesture.cpp)
  hrc_add_tool(hrc-gesture SOURCES src/tools/hrc_gesture.cpp LINK hrc::vision_core)
  hrc_add_test(test_gesture_filter SOURCES tests/test_gesture_filter.cpp LINK hrc::vision_core)
  hrc_add_test(test_gesture_constraints SOURCES tests/test_gesture_constraints.cpp LINK hrc::vision_core)
  hrc_add_test(test_gesture_model SOURCES tests/test_gesture_model.cpp LINK hrc::vision_core TIMEOUT 120)
endif()

# The service: thin DDS node over the core (hand/pose landmarks -> grasped object, gestures).
if(TARGET hrc::comm)
  hrc_add_tool(hrc-vision SOURCES src/main.cpp src/vision_node.cpp LINK hrc::vision_core hrc::service)
  hrc_add_test(test_vision_service SOURCES tests/test_vision_service.cpp
    LINK hrc::vision_core hrc::service hrc_test_support LABELS dds TIMEOUT 120)
  if(HRC_BUILD_TESTS)
    target_compile_definitions(test_vision_service PRIVATE HRC_VISION_BIN="$<TARGET_FILE:hrc-vision>")
    add_dependencies(test_vision_service hrc-vision)
  endif()
endif()
