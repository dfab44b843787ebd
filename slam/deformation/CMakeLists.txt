add_library(sdslam_deformation
  banded_solver.cc
  energies.cc
  sft_banded.cc
  sft_optimizer.cc
  sft_problem.cc
  sft_references.cc
  template.cc
  window_ba.cc
)
target_include_directories(sdslam_deformation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_deformation PUBLIC sdslam_core Ceres::ceres PRIVATE sdslam_flags)
target_compile_options(sdslam_deformation PRIVATE -fopenmp-simd)
sdslam_precompile(sdslam_deformation <ceres/ceres.h>)
