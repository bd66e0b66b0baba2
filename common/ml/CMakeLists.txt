# hrc::ml: classification metrics, JSON reports, data splits and confusion-matrix plots for the
# learning-based components. No DDS, no libtorch.
find_package(nlohmann_json 3 REQUIRED)

add_library(hrc_ml STATIC
  src/metrics.cpp
  src/report.cpp
  src/split.cpp
  src/plot.cpp
  src/thresholds.cpp)
add_library(hrc::ml ALIAS hrc_ml)
target_include_directories(hrc_ml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrc_ml PUBLIC nlohmann_json::nlohmann_json PRIVATE hrc_warnings)
target_compile_definitions(hrc_ml PRIVATE HRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hrc_add_test(test_ml_metrics SOURCES tests/test_metrics.cpp LINK hrc::ml)
hrc_add_test(test_ml_split SOURCES tests/test_split.cpp LINK hrc::ml)
hrc_add_test(test_ml_report SOURCES tests/test_report.cpp LINK hrc::ml)
hrc_add_test(test_ml_thresholds SOURCES tests/test_thresholds.cpp LINK hrc::ml)
