add_library(sdslam_masking
  masks.cc
)
target_include_directories(sdslam_masking PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_masking PUBLIC sdslam_core opencv_dnn opencv_imgproc
  PRIVATE yaml-cpp sdslam_flags)
