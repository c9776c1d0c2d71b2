# granwave: LAMMPS plugin for sound propagation in granular materials.
# Build against an unmodified LAMMPS source tree and its build:
#   cmake -S . -B build -D LAMMPS_SOURCE_DIR=/path/to/lammps [-D LAMMPS_DIR=<prefix>/lib/cmake/LAMMPS]
cmake_minimum_required(VERSION 3.16)
project(granwave VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "granwave: in-source builds are not allowed; use -B build")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS source tree (the folder holding src/version.h)")
if(NOT LAMMPS_SOURCE_DIR)
  message(FATAL_ERROR "granwave: set -D LAMMPS_SOURCE_DIR=<LAMMPS source tree>")
endif()
include(LAMMPSVersion)
granwave_lammps_version(${LAMMPS_SOURCE_DIR} LAMMPS_VERSION_NUMBER)
message(STATUS "granwave: LAMMPS ${LAMMPS_SOURCE_DIR}, LAMMPS_VERSION_NUMBER ${LAMMPS_VERSION_NUMBER}")

# The plugin must match the LAMMPS build's integer sizes and exception setting.
# Taken from an installed LAMMPS (LAMMPS_DIR = <prefix>/lib/cmake/LAMMPS) when given.
set(GRANWAVE_LAMMPS_SIZES "smallbig" CACHE STRING "LAMMPS integer sizes when LAMMPS_DIR is not given")
option(GRANWAVE_LAMMPS_EXCEPTIONS "LAMMPS built with C++ exceptions (LAMMPS_DIR not given)" ON)
set(lammps_defs "")
find_package(LAMMPS CONFIG QUIET)
if(TARGET LAMMPS::lammps)
  get_target_property(lammps_defs LAMMPS::lammps INTERFACE_COMPILE_DEFINITIONS)
  message(STATUS "granwave: compile definitions of the LAMMPS build: ${lammps_defs}")
else()
  string(TOUPPER ${GRANWAVE_LAMMPS_SIZES} sizes)
  set(lammps_defs LAMMPS_${sizes})
  if(GRANWAVE_LAMMPS_EXCEPTIONS)
    list(APPEND lammps_defs LAMMPS_EXCEPTIONS)
  endif()
  message(STATUS "granwave: no LAMMPS_DIR; assuming ${lammps_defs}")
endif()

find_package(MPI REQUIRED COMPONENTS CXX)

# The engine-neutral contact law (src/contact_law.h, eqs. 1-8): one copy, used by
# the LAMMPS plugin and the C++ tests through this target; tools/liggghts.sh
# copies the same header into LIGGGHTS' tree, which compiles it with LIGGGHTS'
# own flags (without the two below: its sub-model uses the scalar law only).
# No FP traps and no errno from sqrt (LAMMPS enables none): the batched law
# can vectorise.
set(granwave_fp_flags -fno-math-errno -fno-trapping-math)
add_library(granwave_law INTERFACE)
target_include_directories(granwave_law INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(granwave_law INTERFACE cxx_std_17)
target_compile_options(granwave_law INTERFACE ${granwave_fp_flags})

add_library(granwaveplugin MODULE
  src/granwaveplugin.cpp
  src/pair_gran_hooke_stickslip.cpp
  src/pair_gran_hertz_stickslip.cpp
  src/fix_neigh_history_granwave.cpp
  src/fix_wave_source.cpp
  src/compute_stress_layer.cpp)
target_include_directories(granwaveplugin PRIVATE src ${LAMMPS_SOURCE_DIR}/src)
target_compile_definitions(granwaveplugin PRIVATE LAMMPS_VERSION_NUMBER=${LAMMPS_VERSION_NUMBER} ${lammps_defs})
if(EXISTS ${LAMMPS_SOURCE_DIR}/src/fix_store_atom.h)
  target_compile_definitions(granwaveplugin PRIVATE GRANWAVE_HAVE_FIX_STORE_ATOM=1)
endif()
# API probes of the tree (src/granwave_lammps_compat.h): what a release removed
# or added, where the release number alone is not pinned down
file(STRINGS ${LAMMPS_SOURCE_DIR}/src/pair.h has_radii2cut REGEX "radii2cut")
file(STRINGS ${LAMMPS_SOURCE_DIR}/src/modify.h has_get_fix_by_id REGEX "get_fix_by_id")
file(STRINGS ${LAMMPS_SOURCE_DIR}/src/modify.h has_get_compute_by_id REGEX "get_compute_by_id")
foreach(probe has_radii2cut has_get_fix_by_id has_get_compute_by_id)
  if(${probe})
    set(${probe} 1)
  else()
    set(${probe} 0)
  endif()
endforeach()
target_compile_definitions(granwaveplugin PRIVATE GRANWAVE_PAIR_HAS_RADII2CUT=${has_radii2cut}
                                                  GRANWAVE_HAVE_GET_FIX_BY_ID=${has_get_fix_by_id}
                                                  GRANWAVE_HAVE_GET_COMPUTE_BY_ID=${has_get_compute_by_id})
message(STATUS "granwave: Pair::radii2cut ${has_radii2cut}, Modify::get_fix_by_id ${has_get_fix_by_id}, "
               "get_compute_by_id ${has_get_compute_by_id}")
target_link_libraries(granwaveplugin PRIVATE granwave_law MPI::MPI_CXX)
target_compile_options(granwaveplugin PRIVATE -Wall -Wextra -Wno-unused-parameter)
option(GRANWAVE_NATIVE "Optimise for this machine's CPU (-march=native); not for other CPUs" OFF)
if(GRANWAVE_NATIVE)
  target_compile_options(granwaveplugin PRIVATE -march=native)
endif()
# plugin.so suffix: LAMMPS auto-loads *plugin.so files from LAMMPS_PLUGIN_PATH
set_target_properties(granwaveplugin PROPERTIES PREFIX "" SUFFIX ".so" LINK_FLAGS "-rdynamic")
install(TARGETS granwaveplugin LIBRARY DESTINATION lib/granwave)

# The layer record's number parser of the Python package (python/granwave/io.py loads it
# with ctypes; tools/build.sh installs it beside the package): no LAMMPS, no MPI
add_library(granwave_record SHARED src/record_reader.cpp)
target_compile_options(granwave_record PRIVATE -Wall -Wextra)
install(TARGETS granwave_record LIBRARY DESTINATION lib/granwave)

# Unit tests of the engine-neutral contact law (no LAMMPS run); each gtest is a
# ctest entry of its own (gtest_discover_tests), so a GTEST_SKIP is counted as a skip
option(GRANWAVE_TESTS "Build the C++ unit tests" ON)
if(GRANWAVE_TESTS)
  find_package(GTest)
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "granwave: GoogleTest not found (Debian package libgtest-dev, installed by "
                        "tools/provision.sh); -D GRANWAVE_TESTS=OFF builds the plugin without the C++ unit tests")
  endif()
  include(GoogleTest)
  enable_testing()
  add_executable(test_contact_law tests/cpp/test_contact_law.cpp)
  target_link_libraries(test_contact_law PRIVATE granwave_law GTest::gtest_main)
  gtest_discover_tests(test_contact_law)
  add_executable(test_hertz_law tests/cpp/test_hertz_law.cpp)
  target_link_libraries(test_hertz_law PRIVATE granwave_law GTest::gtest_main)
  gtest_discover_tests(test_hertz_law)
endif()
