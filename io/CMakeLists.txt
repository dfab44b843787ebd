# The file formats of docs/formats.md (shared/spec/FORMATS.md): sequences, runs, calibration,
# TUM poses, tracks, PLY, vertices.bin, YAML and JSON writing, atomic writes.
add_library(sdslam_io
  atomic_file.cc
  calib_io.cc
  csv.cc
  json_writer.cc
  ply_io.cc
  run_detail_io.cc
  run_io.cc
  sequence_reader.cc
  sequence_writer.cc
  text_io.cc
  tracks_io.cc
  tum_io.cc
  yaml_writer.cc
)
target_include_directories(sdslam_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_io
  PUBLIC sdslam_core opencv_core opencv_imgcodecs
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json sdslam_flags)
sdslam_precompile_reuse(sdslam_io sdslam_core)
