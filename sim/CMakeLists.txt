add_library(sdslam_sim
  procedural.cc
  renderer.cc
  scenes.cc
  synthesize.cc
  tools.cc
)
target_include_directories(sdslam_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_sim PUBLIC sdslam_core sdslam_io PRIVATE OSMesa::OSMesa sdslam_flags)
sdslam_precompile_reuse(sdslam_sim sdslam_core)
