add_library(sdslam_core
  camera.cc
  image.cc
  mesh.cc
  status.cc
  tracking_state.cc
  io/atomic_file.cc
  io/calib_io.cc
  io/csv.cc
  io/json_writer.cc
  io/run_io.cc
  metrics/evaluate.cc
  metrics/point_tracking.cc
  metrics/scale_fit.cc
  metrics/sim3.cc
  io/tum_io.cc
  io/tracks_io.cc
  io/ply_io.cc
  io/yaml_writer.cc
  io/sequence_reader.cc
  io/sequence_writer.cc
  io/text_io.cc
)
target_include_directories(sdslam_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads
  PRIVATE sdslam_flags)
