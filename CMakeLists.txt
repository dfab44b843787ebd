cmake_minimum_required(VERSION 3.20)
project(sdslam VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SDSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SDSLAM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SDSLAM_NATIVE "Compile with -march=native" OFF)
option(SDSLAM_ASAN "Build with AddressSanitizer and UBSan" OFF)
option(SDSLAM_TSAN "Build with ThreadSanitizer" OFF)
option(SDSLAM_WERROR "Treat compiler warnings as errors" OFF)
option(SDSLAM_FUZZ "Build the libFuzzer targets (clang; with ASan and UBSan)" OFF)
option(SDSLAM_PCH "Precompile the heavy third-party headers of each large target" ON)
option(SDSLAM_UNITY "Unity build: compile a target's sources in batches of 8 (a clean build 0.59x the time)" ON)

# Precompiled headers: Eigen, OpenCV, Ceres, GoogleTest, ... parsed once per target instead of
# once per file (docs/development.md: the build's share of the CI time).
set(SDSLAM_PCH_BASE <algorithm> <map> <memory> <string> <vector> <Eigen/Core> <Eigen/Geometry>
                    <opencv2/core.hpp>)
function(sdslam_precompile target)
  if(SDSLAM_PCH)
    target_precompile_headers(${target} PRIVATE ${SDSLAM_PCH_BASE} ${ARGN})
  endif()
endfunction()
# Targets with the same flags share one precompiled header instead of building their own
# (-Winvalid-pch below warns if the compiler ever had to ignore it).
function(sdslam_precompile_reuse target from)
  if(SDSLAM_PCH)
    target_precompile_headers(${target} REUSE_FROM ${from})
  endif()
endfunction()

# Warnings and sanitizers through one interface target: no global flags.
add_library(sdslam_flags INTERFACE)
target_compile_options(sdslam_flags INTERFACE -Wall -Wextra -Winvalid-pch)
if(SDSLAM_WERROR)
  target_compile_options(sdslam_flags INTERFACE -Werror)
endif()
if(SDSLAM_NATIVE)
  target_compile_options(sdslam_flags INTERFACE -march=native)
endif()
if(SDSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SDSLAM_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ "
                        "-DCMAKE_C_COMPILER=clang -DSDSLAM_FUZZ=ON (Debian: clang, libclang-rt-dev)")
  endif()
  target_compile_options(sdslam_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_definitions(sdslam_flags INTERFACE SDSLAM_SANITIZED)
  target_link_options(sdslam_flags INTERFACE -fsanitize=address,undefined)
endif()
if(SDSLAM_ASAN)
  # -fno-sanitize-recover: undefined behaviour fails the test instead of printing and going on.
  target_compile_options(sdslam_flags INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_definitions(sdslam_flags INTERFACE SDSLAM_SANITIZED)
  target_link_options(sdslam_flags INTERFACE -fsanitize=address,undefined)
endif()
if(SDSLAM_TSAN)
  target_compile_options(sdslam_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_compile_definitions(sdslam_flags INTERFACE SDSLAM_SANITIZED SDSLAM_THREAD_SANITIZED)
  target_link_options(sdslam_flags INTERFACE -fsanitize=thread)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video videoio features2d calib3d dnn)
find_package(Ceres REQUIRED)
find_package(CGAL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_library(OSMESA_LIBRARY NAMES OSMesa REQUIRED)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
add_library(OSMesa::OSMesa UNKNOWN IMPORTED)
set_target_properties(OSMesa::OSMesa PROPERTIES
  IMPORTED_LOCATION ${OSMESA_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${OSMESA_INCLUDE_DIR})

# Unity build (docs/development.md): a target's sources are compiled in batches, each batch one
# translation unit, so the shared headers are parsed and their templates instantiated once per
# batch instead of once per file. The sanitizer builds below compile file by file, which keeps
# every source compiling on its own includes.
if(SDSLAM_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(sim)
add_subdirectory(slam)
add_subdirectory(experiments)

if(SDSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# ThreadSanitizer check of the threaded system: a separate build with SDSLAM_TSAN=ON that runs
# system_tests (cmake --build build --target tsan_check).
if(SDSLAM_BUILD_TESTS AND NOT SDSLAM_TSAN)
  add_custom_target(tsan_check
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_BINARY_DIR}/tsan -DSDSLAM_TSAN=ON
            -DSDSLAM_BUILD_BENCH=OFF -DSDSLAM_UNITY=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR}/tsan --target system_tests -j2
    # LP_NUM_THREADS=0: llvmpipe renders the test sequence without its own (uninstrumented) threads;
    # tests/tsan.supp: CHOLMOD's OpenMP regions (the window adjustment's sparse solve), whose
    # uninstrumented runtime TSan cannot see synchronise.
    COMMAND ${CMAKE_COMMAND} -E env
            "TSAN_OPTIONS=halt_on_error=1 suppressions=${PROJECT_SOURCE_DIR}/tests/tsan.supp"
            LP_NUM_THREADS=0 ${CMAKE_BINARY_DIR}/tsan/bin/system_tests
    USES_TERMINAL
    COMMENT "ThreadSanitizer: system_tests in ${CMAKE_BINARY_DIR}/tsan")
endif()
# AddressSanitizer + UBSan check: a separate build with SDSLAM_ASAN=ON that runs the unit, e2e,
# command-line and fuzz tests (cmake --build build --target asan_check; docs/testing.md).
if(SDSLAM_BUILD_TESTS AND NOT SDSLAM_ASAN AND NOT SDSLAM_TSAN AND NOT SDSLAM_FUZZ)
  add_custom_target(asan_check
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_BINARY_DIR}/asan -DSDSLAM_ASAN=ON
            -DSDSLAM_BUILD_BENCH=OFF -DSDSLAM_UNITY=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR}/asan -j2
    # Leaks are not checked: llvmpipe and OpenCV's plugins keep allocations to the end.
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0:halt_on_error=1
            UBSAN_OPTIONS=print_stacktrace=1 LP_NUM_THREADS=0
            ctest --test-dir ${CMAKE_BINARY_DIR}/asan -j2 --output-on-failure
            -E "^(format_check|slurm_sweep|report_browser)$"
    USES_TERMINAL VERBATIM
    COMMENT "AddressSanitizer + UBSan: the test suite in ${CMAKE_BINARY_DIR}/asan")
endif()
# Every numeric option of every sdslam command at extreme values (run in both modes): no crash,
# no hang (cmake --build build --target option_extremes; docs/testing.md). Outside the suite:
# ~1800 runs.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_custom_target(option_extremes
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/option_extremes.py
            --sdslam $<TARGET_FILE:sdslam> --work ${CMAKE_BINARY_DIR}/option_extremes
    DEPENDS sdslam
    USES_TERMINAL VERBATIM
    COMMENT "Every numeric option of every sdslam command at extreme values")
endif()
if(SDSLAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
