add_executable(bench_simulate bench_simulate.cc)
target_link_libraries(bench_simulate PRIVATE sdslam_sim benchmark::benchmark sdslam_flags)
add_executable(bench_lk bench_lk.cc)
target_link_libraries(bench_lk PRIVATE sdslam_sim sdslam_photometric benchmark::benchmark sdslam_flags)
