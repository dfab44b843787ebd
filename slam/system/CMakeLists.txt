add_library(sdslam_system
  mapper.cc
  system.cc
)
target_include_directories(sdslam_system PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_system PUBLIC sdslam_core sdslam_photometric sdslam_features sdslam_deformation
  sdslam_mapping Threads::Threads PRIVATE sdslam_flags)
