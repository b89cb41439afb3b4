cmake_minimum_required(VERSION 3.25)
project(flockbox VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# --- Dependencies: Debian 12 packages only (see README). Nothing is downloaded. ---
option(BUILD_TESTING "Build the test suite" ON)
find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # PNG frames: fast whole-buffer deflate
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)  # trace_format = "hdf5" (trace/trace.h5, io/hdf5_table.hpp)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(MPI COMPONENTS CXX)
# The Python module `flockbox` (src/python, docs/python.md): pybind11 from Debian, built against Debian's
# interpreter (it has python3-numpy) even when another python3 comes first on PATH.
option(FLOCKBOX_PYTHON "Build the Python module into build/python/flockbox" ON)
if(FLOCKBOX_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python module is built for")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  # The layers' static libraries are linked into the extension module; no interposition is wanted,
  # so PIC code keeps the same inlining.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Warnings for our own code only.
add_library(flockbox_warnings INTERFACE)
target_compile_options(flockbox_warnings INTERFACE -Wall -Wextra -Wpedantic)

add_compile_definitions(FLOCKBOX_VERSION="${PROJECT_VERSION}")
# The source path lives in one generated header, included only where it is used, so that the other
# translation units do not depend on where the checkout is (compiler caches can share them).
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/generated/flockbox_source_dir.hpp
     CONTENT "#pragma once\n#define FLOCKBOX_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\"\n")
include_directories(${PROJECT_BINARY_DIR}/generated)

include(cmake/flockbox_helpers.cmake)
include(cmake/sanitizers.cmake)  # FLOCKBOX_SANITIZE / FLOCKBOX_FUZZ: flags for every target below

add_subdirectory(src)

include(CTest)
if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOT FLOCKBOX_SANITIZE)
  add_subdirectory(bench)
endif()
if(FLOCKBOX_FUZZ)
  add_subdirectory(fuzz)
endif()
