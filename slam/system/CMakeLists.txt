add_library(sdslam_system
  deformable_map.cc
  initializer.cc
  keyframe_policy.cc
  mapper.cc
  mapping_job.cc
  mapping_worker.cc
  options.cc
  rest_transfer.cc
  system.cc
  system_init.cc
  system_relocalise.cc
  system_tracking.cc
  tracking_steps.cc
  orb_steps.cc
)
target_include_directories(sdslam_system PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_system PUBLIC sdslam_core sdslam_photometric sdslam_features sdslam_deformation
  sdslam_mapping sdslam_relocalization Threads::Threads PRIVATE sdslam_flags)
sdslam_precompile_reuse(sdslam_system sdslam_core)
