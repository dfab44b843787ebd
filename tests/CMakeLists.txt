include(GoogleTest)

add_library(sdslam_test_util INTERFACE)
target_include_directories(sdslam_test_util INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(sdslam_test_util INTERFACE SDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SDSLAM_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test_cache")
# The sequences the test processes share (tests/sequence_cache.h), emptied at the start of every
# ctest run.
add_test(NAME test_cache_clear COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/test_cache)
set_tests_properties(test_cache_clear PROPERTIES FIXTURES_SETUP test_cache)
target_link_libraries(sdslam_test_util INTERFACE GTest::gtest GTest::gmock GTest::gtest_main
  nlohmann_json::nlohmann_json yaml-cpp)

# One executable per layer; each *_test.cc mirrors a source file.
add_executable(core_tests
  core/camera_test.cc
  core/image_test.cc
  core/mesh_test.cc
  core/plane_fit_test.cc
  core/rigid3_test.cc
  core/thread_pool_test.cc
  io/calib_io_test.cc
  io/io_test.cc
  io/sequence_test.cc
  io/hostile_input_test.cc
  core/metrics/scale_fit_test.cc
)
target_link_libraries(core_tests PRIVATE sdslam_core sdslam_io sdslam_test_util sdslam_flags)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

add_executable(sim_tests
  sim/renderer_test.cc
  sim/scenes_test.cc
  sim/synthesize_test.cc
  sim/procedural_test.cc
  sim/tools_test.cc
)
target_link_libraries(sim_tests PRIVATE sdslam_sim sdslam_test_util sdslam_flags)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

add_executable(slam_tests
  slam/deformation/energies_test.cc
  slam/deformation/sft_optimizer_test.cc
  slam/deformation/sft_references_test.cc
  slam/deformation/template_test.cc
  slam/deformation/window_ba_test.cc
  slam/deformation/banded_solver_test.cc
  slam/mapping/bspline_grid_test.cc
  slam/mapping/views_surface_test.cc
  slam/mapping/nrsfm_test.cc
  slam/mapping/spline_warp_test.cc
  slam/mapping/template_builder_test.cc
  slam/features/keypoints_test.cc
  slam/features/orb_matcher_test.cc
  slam/features/vocabulary_test.cc
  slam/relocalization/relocaliser_test.cc
  slam/photometric/lk_tracker_test.cc
  slam/photometric/ssim_test.cc
)
target_link_libraries(slam_tests PRIVATE sdslam_photometric sdslam_features sdslam_relocalization sdslam_deformation sdslam_mapping sdslam_test_util sdslam_flags)
gtest_discover_tests(slam_tests DISCOVERY_TIMEOUT 60)

# The system in-process (threads): also the ThreadSanitizer target's test.
add_executable(system_tests
  slam/system/system_test.cc
  slam/system/mapper_test.cc
  slam/system/deformable_map_test.cc
  slam/system/keyframe_policy_test.cc
  slam/system/mapping_job_test.cc
  slam/system/mapping_worker_test.cc
  slam/system/tracking_steps_test.cc
  slam/system/rest_transfer_test.cc
  slam/masking/masks_test.cc
)
target_link_libraries(system_tests PRIVATE sdslam_system sdslam_masking sdslam_eval sdslam_sim sdslam_test_util sdslam_flags)
gtest_discover_tests(system_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST)

# End-to-end: generated sequences in a temporary folder, scored by the evaluator.
add_executable(e2e_tests eval/evaluate_test.cc e2e/sft_test.cc e2e/track_test.cc)
target_link_libraries(e2e_tests PRIVATE sdslam_sim sdslam_cli sdslam_test_util sdslam_flags)
gtest_discover_tests(e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED test_cache)

add_executable(cli_tests experiments/simulate_cmd_test.cc experiments/evaluate_cmd_test.cc experiments/sft_cmd_test.cc experiments/nrsfm_cmd_test.cc experiments/run_cmd_test.cc experiments/option_table_test.cc experiments/frame_source_test.cc experiments/sweep_cmd_test.cc experiments/vocabulary_cmd_test.cc experiments/segment_cmd_test.cc experiments/output_dir_test.cc experiments/hostile_cli_test.cc experiments/report_test.cc)
target_link_libraries(cli_tests PRIVATE sdslam_cli sdslam_test_util sdslam_flags)
target_compile_definitions(cli_tests PRIVATE SDSLAM_BIN="$<TARGET_FILE:sdslam>")
add_dependencies(cli_tests sdslam)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED test_cache)

# The fuzz suite (tests/fuzz/): every reader against seeded hostile variants of valid files.
add_library(sdslam_fuzz_targets STATIC fuzz/fuzz_targets.cc)
target_include_directories(sdslam_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(sdslam_fuzz_targets PRIVATE SDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sdslam_fuzz_targets PUBLIC sdslam_cli sdslam_sim sdslam_eval sdslam_flags
  yaml-cpp)
add_executable(fuzz_tests fuzz/fuzz_test.cc)
target_link_libraries(fuzz_tests PRIVATE sdslam_fuzz_targets sdslam_test_util sdslam_flags)
# One ctest test for all readers: one process generates the fixture once (each target's figures
# are in its output).
add_test(NAME fuzz_suite COMMAND fuzz_tests)
set_tests_properties(fuzz_suite PROPERTIES TIMEOUT 300)
if(SDSLAM_FUZZ)
  foreach(t calib times sequence_yaml poses tracks ply ply_binary vertices image depth frames_csv
            points_csv trajectory run_yaml vocabulary config sweep_config)
    add_executable(fuzz_${t} fuzz/libfuzzer_main.cc)
    target_compile_definitions(fuzz_${t} PRIVATE SDSLAM_FUZZ_TARGET="${t}")
    target_link_libraries(fuzz_${t} PRIVATE sdslam_fuzz_targets sdslam_flags)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The independent checker from shared/ (it shares no code with the project), when present.
set(SDSLAM_CHECKER ${PROJECT_SOURCE_DIR}/../shared/tools/check_sequence.py)
find_program(SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(EXISTS ${SDSLAM_CHECKER} AND SYSTEM_PYTHON3)
  set(FIXTURE_DIR ${CMAKE_BINARY_DIR}/test_sequences)
  foreach(spec "mandala_l0;mandala;0;--expect-rigid" "mandala_l4;mandala;4;--expect-deforming"
               "heart;heart;2;--expect-tools")
    list(GET spec 0 name)
    list(GET spec 1 scene)
    list(GET spec 2 level)
    list(GET spec 3 expect)
    add_test(NAME simulate_fixture_${name}
             COMMAND $<TARGET_FILE:sdslam> simulate --scene ${scene} --level ${level} --frames 20
                     --width 320 --height 240 --grid 61 --seed 3 --quiet --out ${FIXTURE_DIR}/${name})
    set_tests_properties(simulate_fixture_${name} PROPERTIES FIXTURES_SETUP seq_${name})
    add_test(NAME check_sequence_${name} COMMAND ${SYSTEM_PYTHON3} ${SDSLAM_CHECKER} ${FIXTURE_DIR}/${name} ${expect})
    set_tests_properties(check_sequence_${name} PROPERTIES FIXTURES_REQUIRED seq_${name})
  endforeach()
endif()

# The scripts' own tests, on made-up inputs whose answer is known.
if(SYSTEM_PYTHON3)
  add_test(NAME script_error_around_loss
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/error_around_loss_test.py)
  add_test(NAME script_scale_by_template
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/scale_by_template_test.py)
  add_test(NAME script_point_distances
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/point_distances_test.py)
  add_test(NAME script_track_life
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/track_life_test.py)
  add_test(NAME script_track_drift
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/track_drift_test.py)
  add_test(NAME script_accuracy_bars
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/accuracy_bars_test.py)
  # The training script's calibration path against `sdslam segment`, pixel for pixel.
  add_test(NAME script_segmenter_path
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/segmenter_path_test.py
                   $<TARGET_FILE:sdslam>)
  # The stem architecture (--stem) exported as the script does, run by OpenCV's dnn module
  # (skipped, and says so, without python3-torch).
  add_test(NAME script_segmenter_stem
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/segmenter_stem_test.py)
  set_tests_properties(script_segmenter_stem PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Every source formatted by .clang-format (skipped, and says so, where clang-format is absent).
add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(format_check PROPERTIES SKIP_RETURN_CODE 77)

# The Slurm backend of `sdslam sweep` on a real one-node cluster (skipped, and says so, where
# Slurm is not installed or the test is not root).
add_test(NAME slurm_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep_test.sh
                                  $<TARGET_FILE:sdslam> ${PROJECT_SOURCE_DIR})
# COST: a fresh build directory has no timings yet, and ctest would start the two longest tests
# (about 45 and 35 s) last, after everything else; started first they overlap the rest.
set_tests_properties(slurm_sweep PROPERTIES SKIP_RETURN_CODE 77 LABELS slurm TIMEOUT 1200 COST 1000)

# `sdslam report` pages in headless Chromium (skipped, and says so, where Chromium, ChromeDriver
# or python3-selenium is missing).
add_test(NAME report_browser COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/report_browser_test.sh
                                     $<TARGET_FILE:sdslam> ${PROJECT_SOURCE_DIR})
set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 LABELS browser TIMEOUT 600 COST 900)

sdslam_precompile(core_tests <gtest/gtest.h>)
foreach(t sim_tests slam_tests system_tests e2e_tests cli_tests fuzz_tests)
  sdslam_precompile_reuse(${t} core_tests)
endforeach()
