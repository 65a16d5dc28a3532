# Google Benchmark binaries. Every executable is named ibvs_bench_* and added with
# ibvs_add_benchmark(); the list of their paths is written to
# <build>/benchmarks/benchmarks.txt, which scripts/bench and scripts/test run one by one.
#
# To add a benchmark file later (vision, the frame-to-command loop):
#   ibvs_add_benchmark(ibvs_bench_vision vision_bench.cpp)            # a new binary, or
#   list(APPEND IBVS_VISP_BENCH_SOURCES visp_dot_bench.cpp)           # more ViSP comparisons,
#   list(APPEND IBVS_VISP_ADAPTER_SOURCES visp_dot.cpp)               # with their C++17 ViSP side
# (visp_pose.cpp and visp_pose_bench.cpp, vpPose next to the planar pose fit, are added that way
# when ViSP's vision module is installed.)
# Files register their benchmarks themselves (benchmark::RegisterBenchmark from a static
# initializer); bench_main.cpp supplies main(), which exits 1 if a benchmark reported an error.
find_package(benchmark REQUIRED)

# main(), and the heap counter of support/ behind the "allocs_per_step" counter.
add_library(ibvs_bench_support OBJECT bench_main.cpp)
target_link_libraries(ibvs_bench_support PUBLIC ibvs::ibvs ibvs_warnings benchmark::benchmark
                                                ibvs_heap_counter)
target_include_directories(ibvs_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_custom_target(ibvs_benchmarks)
set(IBVS_BENCHMARK_TARGETS "")

function(ibvs_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ibvs_bench_support ibvs_heap_counter)
  add_dependencies(ibvs_benchmarks ${name})
  set(IBVS_BENCHMARK_TARGETS ${IBVS_BENCHMARK_TARGETS} ${name} PARENT_SCOPE)
endfunction()

ibvs_add_benchmark(ibvs_bench_core core_bench.cpp pose_bench.cpp)

# Dot detection, tracking and the frame-to-wheel-command step on rendered frames.
ibvs_add_benchmark(ibvs_bench_vision vision_bench.cpp)

# --- ViSP, the reference the paper used: optional -------------------------------------------
# Debian's ViSP CMake package comes with libvisp-dev (every module); with only the modules this
# needs (libvisp-vs-dev pulls core and visual_features; libvisp-blob-dev for vpDot2) there is
# no VISPConfig.cmake, so the headers and libraries are looked up directly.
option(IBVS_BENCH_VISP "Build the ViSP comparison benchmarks when ViSP is found" ON)
set(IBVS_VISP_BENCH_SOURCES visp_servo_bench.cpp)
# ViSP-side sources: compiled as C++17 without ibvs (ViSP 3.5's headers are not valid C++20).
set(IBVS_VISP_ADAPTER_SOURCES visp_servo.cpp)
set(IBVS_VISP_FOUND OFF)
if(IBVS_BENCH_VISP)
  find_package(VISP QUIET COMPONENTS visp_core visp_visual_features visp_vs)
  if(VISP_FOUND)
    add_library(ibvs_visp INTERFACE)
    target_include_directories(ibvs_visp SYSTEM INTERFACE ${VISP_INCLUDE_DIRS})
    target_link_libraries(ibvs_visp INTERFACE ${VISP_LIBRARIES})
    set(IBVS_VISP_FOUND ON)
    set(_ibvs_visp_how "VISPConfig.cmake ${VISP_VERSION}")
  else()
    find_path(IBVS_VISP_INCLUDE_DIR visp3/vs/vpServo.h PATH_SUFFIXES ${CMAKE_LIBRARY_ARCHITECTURE})
    find_library(IBVS_VISP_VS_LIBRARY visp_vs)
    find_library(IBVS_VISP_FEATURES_LIBRARY visp_visual_features)
    find_library(IBVS_VISP_CORE_LIBRARY visp_core)
    if(IBVS_VISP_INCLUDE_DIR AND IBVS_VISP_VS_LIBRARY AND IBVS_VISP_FEATURES_LIBRARY AND IBVS_VISP_CORE_LIBRARY)
      add_library(ibvs_visp INTERFACE)
      target_include_directories(ibvs_visp SYSTEM INTERFACE ${IBVS_VISP_INCLUDE_DIR})
      target_link_libraries(ibvs_visp INTERFACE
        ${IBVS_VISP_VS_LIBRARY} ${IBVS_VISP_FEATURES_LIBRARY} ${IBVS_VISP_CORE_LIBRARY})
      # vpDot2 (module blob), for the tracking comparison when it is added.
      find_library(IBVS_VISP_BLOB_LIBRARY visp_blob)
      if(IBVS_VISP_BLOB_LIBRARY)
        target_link_libraries(ibvs_visp INTERFACE ${IBVS_VISP_BLOB_LIBRARY})
      endif()
      set(IBVS_VISP_FOUND ON)
      set(_ibvs_visp_how "headers in ${IBVS_VISP_INCLUDE_DIR}")
    endif()
  endif()
endif()

if(IBVS_VISP_FOUND)
  message(STATUS "ibvs benchmarks: ViSP found (${_ibvs_visp_how}), building ibvs_bench_visp")
  # vpPose (module vision, libvisp-vision-dev) next to PlanarPoseEstimator, when installed.
  find_path(IBVS_VISP_VISION_INCLUDE_DIR visp3/vision/vpPose.h
            HINTS ${VISP_INCLUDE_DIRS} ${IBVS_VISP_INCLUDE_DIR} PATH_SUFFIXES ${CMAKE_LIBRARY_ARCHITECTURE})
  find_library(IBVS_VISP_VISION_LIBRARY visp_vision)
  if(IBVS_VISP_VISION_INCLUDE_DIR AND IBVS_VISP_VISION_LIBRARY)
    list(APPEND IBVS_VISP_ADAPTER_SOURCES visp_pose.cpp)
    list(APPEND IBVS_VISP_BENCH_SOURCES visp_pose_bench.cpp)
    target_include_directories(ibvs_visp SYSTEM INTERFACE ${IBVS_VISP_VISION_INCLUDE_DIR})
    target_link_libraries(ibvs_visp INTERFACE ${IBVS_VISP_VISION_LIBRARY})
  else()
    message(STATUS "ibvs benchmarks: ViSP's vision module (vpPose) not found, no PlanarPose comparison")
  endif()
  add_library(ibvs_visp_adapter STATIC ${IBVS_VISP_ADAPTER_SOURCES})
  set_target_properties(ibvs_visp_adapter PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_link_libraries(ibvs_visp_adapter PUBLIC ibvs_visp PRIVATE ibvs_warnings)
  target_include_directories(ibvs_visp_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # vpDot2 next to DotTracker, with the bridge the accuracy tool uses (bridges/visp).
  if(TARGET ibvs_visp_dot2)
    list(APPEND IBVS_VISP_BENCH_SOURCES visp_dot_bench.cpp)
  endif()
  ibvs_add_benchmark(ibvs_bench_visp ${IBVS_VISP_BENCH_SOURCES})
  target_link_libraries(ibvs_bench_visp PRIVATE ibvs_visp_adapter $<TARGET_NAME_IF_EXISTS:ibvs_visp_dot2>)
else()
  message(STATUS "ibvs benchmarks: ViSP not found, no ibvs_bench_visp")
endif()

# The list every runner reads: one executable path per line.
set(_ibvs_bench_list "")
foreach(_target IN LISTS IBVS_BENCHMARK_TARGETS)
  string(APPEND _ibvs_bench_list "$<TARGET_FILE:${_target}>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/benchmarks.txt CONTENT "${_ibvs_bench_list}")

# Not a benchmark: runs one stage K times for the instruction counts behind the BeagleBone Black
# estimate (scripts/bbb-estimate, docs/bbb.md). Needs no Google Benchmark.
add_executable(ibvs_stage_workload stage_workload.cpp)
target_link_libraries(ibvs_stage_workload PRIVATE ibvs::ibvs ibvs_support ibvs_warnings)
target_include_directories(ibvs_stage_workload PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
