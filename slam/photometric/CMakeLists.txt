add_library(sdslam_photometric
  lk_tracker.cc
  opencv_lk.cc
  options.cc
  ssim.cc
)
target_include_directories(sdslam_photometric PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_photometric PUBLIC sdslam_core opencv_video PRIVATE sdslam_flags)
target_compile_options(sdslam_photometric PRIVATE -fopenmp-simd)
