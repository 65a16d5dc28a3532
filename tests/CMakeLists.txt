# One test binary per area keeps the build small on two cores and the qemu run short.
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# Shared helpers for every test binary: scalar lists, tolerances, random generators.
# Every test TU force-includes eigen_checked.hpp, which makes Eigen's heap use countable by
# AllocationCounter (allocation_counter.hpp), then svd_instances.hpp, which keeps the law's SVDs
# from being compiled again in every file that runs the law.
add_library(ibvs_test_support STATIC support/allocation_counter.cpp support/svd_instances.cpp)
target_include_directories(ibvs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_options(ibvs_test_support PUBLIC
  "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/support/eigen_checked.hpp"
  "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/support/svd_instances.hpp")
target_link_libraries(ibvs_test_support PUBLIC ibvs::ibvs ibvs_support ibvs_warnings GTest::gtest GTest::gtest_main rapidcheck
                                         PRIVATE ibvs_heap_counter)
# The bbb and sanitize presets run the typed tests in float only (test_support.hpp).
option(IBVS_TEST_FLOAT_ONLY "Run the typed tests in float only (instantiation.cpp still compiles both)" OFF)
if(IBVS_TEST_FLOAT_ONLY)
  target_compile_definitions(ibvs_test_support PUBLIC IBVS_TEST_FLOAT_ONLY)
endif()

# ibvs_add_test_binary(name sources...): a GoogleTest binary whose tests ctest lists one by one,
# labelled with its area (the folder's name: core, sim, vision, hal; or IBVS_TEST_AREA) so that `ctest -L core` works.
# The per-test timeout only catches a hang. Under an emulator (the bbb preset runs every test in
# qemu-arm) tests run 10-30 times slower: the closed-loop vision tests took 230-270 s each under
# qemu-arm on the shared 2-core build machine, too close to the native 300 s.
function(ibvs_add_test_binary name)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    set(IBVS_TEST_TIMEOUT 1200)
  else()
    set(IBVS_TEST_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ibvs_test_support)
  get_filename_component(area ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(DEFINED IBVS_TEST_AREA)
    set(area ${IBVS_TEST_AREA})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${IBVS_TEST_TIMEOUT} LABELS ${area})
endfunction()

foreach(area core pose sim vision hal)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
if(IBVS_BUILD_FIRMWARE)
  add_subdirectory(firmware)
endif()

# Building a downstream project against the installed package takes a minute; the dev build does it.
option(IBVS_TEST_CONSUMER "Test find_package(ibvs) and add_subdirectory from an outside project" ON)
if(IBVS_TEST_CONSUMER)
  add_subdirectory(consumer)
endif()
