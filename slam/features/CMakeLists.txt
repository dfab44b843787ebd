add_library(sdslam_features
  keypoints.cc
  orb_matcher.cc
  place_database.cc
  vocabulary.cc
)
target_include_directories(sdslam_features PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_features PUBLIC sdslam_core opencv_features2d opencv_imgproc PRIVATE sdslam_flags)
