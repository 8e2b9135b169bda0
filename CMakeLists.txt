cmake_minimum_required(VERSION 3.20)
project(egom2p VERSION 0.1.0 LANGUAGES CXX)

# Release by default: a Debug LibTorch-heavy build is both slow to compile and slow to run.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EGOM2P_BUILD_TESTS "Build the Catch2 tests" ON)
option(EGOM2P_USE_CCACHE "Use ccache when it is installed" ON)
option(EGOM2P_UNITY_BUILD "Unity builds of the targets with many heavy sources (faster clean builds)" ON)
set(EGOM2P_REALDATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/realdata"
    CACHE PATH "Folder of the real recordings used by tests (design.md §4.2b)")

include(GNUInstallDirs)
include(cmake/egom2p_helpers.cmake)
egom2p_enable_ccache()

# Installed binaries find the project's shared libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

find_package(Torch REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
include(cmake/check_blas.cmake)
egom2p_check_blas()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# One precompiled <torch/torch.h>, built once and reused by every torch-using target.
egom2p_add_torch_pch()

add_subdirectory(framework)
add_subdirectory(models)
add_subdirectory(data)
add_subdirectory(modalities)
add_subdirectory(pipeline)
add_subdirectory(app)

if(EGOM2P_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

egom2p_install_package()
