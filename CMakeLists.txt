cmake_minimum_required(VERSION 3.21)

# The version is written once, in include/ibvs/version.hpp.
file(STRINGS include/ibvs/version.hpp _ibvs_version_lines REGEX "#define IBVS_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*IBVS_VERSION_${_part} ([0-9]+).*" "\\1" _ibvs_${_part} "${_ibvs_version_lines}")
endforeach()

project(ibvs
  VERSION ${_ibvs_MAJOR}.${_ibvs_MINOR}.${_ibvs_PATCH}
  DESCRIPTION "Image-based visual servoing for differential-drive robots (header-only, Eigen)"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(ibvs INTERFACE)
add_library(ibvs::ibvs ALIAS ibvs)
target_include_directories(ibvs INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_compile_features(ibvs INTERFACE cxx_std_20)
target_link_libraries(ibvs INTERFACE Eigen3::Eigen)

option(IBVS_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(IBVS_BUILD_EXAMPLES "Build the programs (apps/ and examples/)" ${PROJECT_IS_TOP_LEVEL})
option(IBVS_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(IBVS_INSTALL "Generate the install rules" ON)
option(IBVS_BUILD_FIRMWARE "Build the ATmega8 firmware (firmware/, needs gcc-avr) and its simavr tests" OFF)
option(IBVS_STATIC_PROGRAMS "Link the example programs statically, to run on any board image" OFF)

if(PROJECT_IS_TOP_LEVEL)
  # Warnings for this project's own programs; the library itself imposes none on its users.
  add_library(ibvs_warnings INTERFACE)
  target_compile_options(ibvs_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    # GCC 12 at -O3 warns falsely inside libstdc++'s std::string (GCC bug 105329), seen in the
    # armhf Release build.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
endif()

if(IBVS_INSTALL)
  set(IBVS_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/ibvs/cmake")
  install(TARGETS ibvs EXPORT ibvsTargets)
  install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT ibvsTargets NAMESPACE ibvs:: DESTINATION "${IBVS_CMAKE_DIR}")
  configure_package_config_file(cmake/ibvsConfig.cmake.in
    "${PROJECT_BINARY_DIR}/ibvsConfig.cmake" INSTALL_DESTINATION "${IBVS_CMAKE_DIR}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/ibvsConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/ibvsConfig.cmake" "${PROJECT_BINARY_DIR}/ibvsConfigVersion.cmake"
    DESTINATION "${IBVS_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/ibvs")
endif()

# Camera calibration files (include/ibvs/calibration/): the one header that needs yaml-cpp (Debian
# libyaml-cpp-dev). The tests and ibvs_servo use it; the rest of the library does not.
if(PROJECT_IS_TOP_LEVEL AND (IBVS_BUILD_TESTS OR IBVS_BUILD_EXAMPLES))
  if(CMAKE_CROSSCOMPILING)
    # Debian's armhf libyaml-cpp-dev cannot be installed next to the native one: the scripts
    # unpack it into IBVS_ARMHF_DEPS (scripts/lib/packages.sh, unpack_packages).
    set(IBVS_ARMHF_DEPS "" CACHE PATH "Where the cross build's unpacked Debian packages are")
    find_library(IBVS_YAML_CPP_ARCHIVE libyaml-cpp.a
                 PATHS "${IBVS_ARMHF_DEPS}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}"
                 NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
    if(NOT IBVS_YAML_CPP_ARCHIVE)
      message(FATAL_ERROR "yaml-cpp for ${CMAKE_LIBRARY_ARCHITECTURE} is not in IBVS_ARMHF_DEPS "
              "(${IBVS_ARMHF_DEPS}). Unpack it: source scripts/lib/packages.sh && "
              "unpack_packages build/deps/armhf libyaml-cpp-dev:armhf")
    endif()
    add_library(yaml-cpp STATIC IMPORTED)
    set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION "${IBVS_YAML_CPP_ARCHIVE}"
                          INTERFACE_INCLUDE_DIRECTORIES "${IBVS_ARMHF_DEPS}/usr/include")
  else()
    find_package(yaml-cpp 0.7 REQUIRED)
  endif()
  add_library(ibvs_calibration INTERFACE)
  target_link_libraries(ibvs_calibration INTERFACE ibvs::ibvs yaml-cpp)
endif()

# What the tests and the benchmarks share: the wall scene and the heap counter.
if(PROJECT_IS_TOP_LEVEL AND (IBVS_BUILD_TESTS OR IBVS_BUILD_BENCHMARKS))
  add_subdirectory(support)
endif()
if(IBVS_BUILD_FIRMWARE)
  add_subdirectory(firmware)
endif()
if(IBVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The optional ViSP bridge (vpDot2) used by both the examples and the benchmarks.
if(PROJECT_IS_TOP_LEVEL AND (IBVS_BUILD_EXAMPLES OR IBVS_BUILD_BENCHMARKS))
  add_subdirectory(bridges/visp)
endif()
if(IBVS_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The product program; its unit tests build without it (the sanitize preset builds no programs).
if(PROJECT_IS_TOP_LEVEL AND (IBVS_BUILD_EXAMPLES OR IBVS_BUILD_TESTS))
  add_subdirectory(apps)
endif()
if(IBVS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
