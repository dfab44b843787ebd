add_library(sdslam_relocalization
  relocaliser.cc
)
target_include_directories(sdslam_relocalization PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_relocalization PUBLIC sdslam_core sdslam_features opencv_calib3d
  PRIVATE sdslam_flags)
