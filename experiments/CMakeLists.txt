add_library(sdslam_cli STATIC
  command_line.cc
  evaluate_cmd.cc
  option_fields.cc
  option_table.cc
  nrsfm_cmd.cc
  nrsfm_experiment.cc
  output_dir.cc
  progress.cc
  frame_source.cc
  lk_seeds.cc
  run_cmd.cc
  run_folder.cc
  sft_cmd.cc
  sft_experiment.cc
  sweep.cc
  sweep_summary.cc
  sweep_cmd.cc
  simulate_cmd.cc
  track_cmd.cc
  track_experiment.cc
  track_surface.cc
  vocabulary_cmd.cc
  assets.cc
  masking.cc
  segment_cmd.cc
  report_cmd.cc
  report_data.cc
  report_encoding.cc
  report_page.cc
)
target_include_directories(sdslam_cli PUBLIC ${PROJECT_SOURCE_DIR})
# sweep finds scripts/plot_sweep.py in the source tree.
target_compile_definitions(sdslam_cli PRIVATE SDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# sdslam report inlines three.js from Debian's libjs-three.
set(SDSLAM_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH "three.js (build/three.min.js, examples/js/controls/OrbitControls.js)")
target_compile_definitions(sdslam_cli PRIVATE SDSLAM_THREE_JS_DIR="${SDSLAM_THREE_JS_DIR}")
target_link_libraries(sdslam_cli PUBLIC sdslam_core sdslam_io sdslam_eval sdslam_sim sdslam_photometric sdslam_deformation sdslam_mapping sdslam_system sdslam_masking opencv_imgcodecs opencv_videoio yaml-cpp nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 sdslam_flags)

add_executable(sdslam main.cc)
target_link_libraries(sdslam PRIVATE sdslam_cli sdslam_flags)
sdslam_precompile(sdslam_cli <yaml-cpp/yaml.h> <nlohmann/json.hpp>)
if(NOT EXISTS "${SDSLAM_THREE_JS_DIR}/build/three.min.js")
  message(WARNING "three.js not found in ${SDSLAM_THREE_JS_DIR}: `sdslam report` will refuse to "
                  "write pages until Debian's libjs-three is installed (scripts/install_deps.sh)")
endif()
