# Helpers shared by every CMakeLists of the project (STYLE 2: one target per folder).

function(egom2p_enable_ccache)
  if(NOT EGOM2P_USE_CCACHE)
    return()
  endif()
  find_program(EGOM2P_CCACHE ccache)
  if(EGOM2P_CCACHE)
    # PCH-friendly settings: without them ccache never hits on a precompiled-header build.
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env
        "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
        ${EGOM2P_CCACHE}
        PARENT_SCOPE)
    message(STATUS "egom2p: using ccache (${EGOM2P_CCACHE})")
  endif()
endfunction()

# An object library that owns the precompiled <torch/torch.h>; targets reuse it (REUSE_FROM),
# so the ~20 s header parse happens once per build instead of once per TU. Worth it for targets
# whose TUs include <torch/torch.h> or torch::nn (models/); a TU that needs only ATen compiles
# faster without it.
function(egom2p_add_torch_pch)
  add_library(egom2p_torch_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/torch_pch.cpp)
  target_link_libraries(egom2p_torch_pch PUBLIC torch)
  target_precompile_headers(egom2p_torch_pch PRIVATE <torch/torch.h>)
  if(EGOM2P_CCACHE)
    target_compile_options(egom2p_torch_pch PRIVATE -fpch-preprocess)
  endif()
endfunction()

# Compiles `target` against the shared precompiled <torch/torch.h>. GCC uses a PCH only under the
# -fpic / -fpie setting it was built with (-fPIC, as for the libraries), so an executable's objects
# are compiled -fPIC too: they still link into a PIE, and without it GCC silently ignores the PCH
# and parses the headers again (-Winvalid-pch says so).
function(egom2p_use_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM egom2p_torch_pch)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
    target_compile_options(${target} PRIVATE -fPIC)
  endif()
endfunction()

# egom2p_add_library(NAME framework SRCS a.cpp ... [LINK deps...] [TORCH_PCH] [UNITY n])
# A SHARED library egom2p_<NAME> with alias egom2p::<NAME>, includes from the repository root.
function(egom2p_add_library)
  cmake_parse_arguments(ARG "TORCH_PCH" "NAME;UNITY" "SRCS;LINK;PRIVATE_LINK" ${ARGN})
  set(target egom2p_${ARG_NAME})
  add_library(${target} SHARED ${ARG_SRCS})
  add_library(egom2p::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/egom2p>)
  target_link_libraries(${target} PUBLIC ${ARG_LINK} PRIVATE ${ARG_PRIVATE_LINK})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME}
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  if(ARG_TORCH_PCH)
    egom2p_use_torch_pch(${target})
  endif()
  if(ARG_UNITY)  # sources per unity batch (egom2p_unity_build)
    egom2p_unity_build(${target} ${ARG_UNITY})
  endif()
  set_property(GLOBAL APPEND PROPERTY EGOM2P_LIBRARIES ${target})
endfunction()

# egom2p_add_modality(NAME gaze SRCS ... [LINK ...] [TORCH_PCH]): an in-tree modality plugin.
# Its registrar runs when the library loads; app and tests link it with --no-as-needed.
# TORCH_PCH only for plugins whose sources include <torch/torch.h>: loading the 570 MB PCH
# costs ~3 s per TU, more than it saves on a TU that needs only ATen.
function(egom2p_add_modality)
  cmake_parse_arguments(ARG "TORCH_PCH" "NAME" "SRCS;LINK" ${ARGN})
  set(pch "")
  if(ARG_TORCH_PCH)
    set(pch TORCH_PCH)
  endif()
  egom2p_add_library(NAME modality_${ARG_NAME} SRCS ${ARG_SRCS}
                     LINK egom2p_framework ${ARG_LINK} ${pch})
  set_property(GLOBAL APPEND PROPERTY EGOM2P_MODALITY_LIBRARIES egom2p_modality_${ARG_NAME})
endfunction()

# Links every in-tree modality plugin into `target`, keeping libraries that no symbol references
# (their static registrars are the point).
function(egom2p_link_builtin_modalities target)
  get_property(mods GLOBAL PROPERTY EGOM2P_MODALITY_LIBRARIES)
  target_link_options(${target} PRIVATE "LINKER:--no-as-needed")
  target_link_libraries(${target} PRIVATE ${mods})
endfunction()

# Installs headers, libraries, the executable and a CMake package, so that out-of-tree plugins
# build with find_package(egom2p) (design.md §2).
function(egom2p_install_package)
  include(CMakePackageConfigHelpers)
  get_property(libs GLOBAL PROPERTY EGOM2P_LIBRARIES)
  install(TARGETS ${libs} EXPORT egom2pTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(TARGETS egom2p RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  foreach(dir framework models data pipeline)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/egom2p/${dir}
            FILES_MATCHING PATTERN "*.h")
  endforeach()
  set(cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/egom2p)
  install(EXPORT egom2pTargets NAMESPACE egom2p:: DESTINATION ${cmake_dir})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/egom2pConfig.cmake.in
    ${PROJECT_BINARY_DIR}/egom2pConfig.cmake INSTALL_DESTINATION ${cmake_dir})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/egom2pConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/egom2pConfig.cmake
                ${PROJECT_BINARY_DIR}/egom2pConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/egom2p_plugin.cmake
          DESTINATION ${cmake_dir})
endfunction()

# Unity build of `target` (design.md §12): its sources compiled `batch` at a time as one TU, so the
# headers they share (<torch/torch.h> and its templates above all) are parsed and instantiated
# once per batch instead of once per file. On 2 cores the 13 torch-using commands of app/ took
# 257 s of compiler time one by one and 77 s in two batches. Off with -DEGOM2P_UNITY_BUILD=OFF
# (an edit then recompiles one file instead of its batch); sources that are compiled together
# must not define the same names in their anonymous namespaces.
function(egom2p_unity_build target batch)
  if(EGOM2P_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  endif()
endfunction()
