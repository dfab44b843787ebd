# The evaluator of docs/metrics.md: a run folder scored against a sequence's ground truth.
add_library(sdslam_eval evaluate.cc track_drift.cc)
target_include_directories(sdslam_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_eval PUBLIC sdslam_core sdslam_io PRIVATE yaml-cpp sdslam_flags)
