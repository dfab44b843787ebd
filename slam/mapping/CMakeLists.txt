add_library(sdslam_mapping
  bspline_grid.cc
  isometric_refine.cc
  nrsfm.cc
  shape_from_normals.cc
  spline_warp.cc
  template_builder.cc
  views_surface.cc
)
target_include_directories(sdslam_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sdslam_mapping PUBLIC sdslam_core CGAL::CGAL Ceres::ceres PRIVATE sdslam_flags)
sdslam_precompile(sdslam_mapping <ceres/ceres.h>)
