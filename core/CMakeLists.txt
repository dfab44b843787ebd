# Types and math: camera, poses, meshes, images, the metric definitions (per-frame scale fits,
# Sim(3), point-tracking scores), RNG, ParallelFor and a thread pool. No file formats: those are io/.
add_library(sdslam_core
  camera.cc
  image.cc
  mesh.cc
  plane_fit.cc
  status.cc
  thread_pool.cc
  tracking_state.cc
  metrics/point_tracking.cc
  metrics/scale_fit.cc
  metrics/sim3.cc
)
target_include_directories(sdslam_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc Threads::Threads
  PRIVATE sdslam_flags)
sdslam_precompile(sdslam_core)
