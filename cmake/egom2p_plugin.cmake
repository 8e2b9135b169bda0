# egom2p_add_plugin(NAME imu SRCS imu_modality.cpp [LINK ...]): an out-of-tree plugin, a shared
# object that `egom2p --plugin FILE` (or `plugins:` / EGOM2P_PLUGINS) loads at startup.
function(egom2p_add_plugin)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;LINK" ${ARGN})
  add_library(${ARG_NAME} MODULE ${ARG_SRCS})
  set_target_properties(${ARG_NAME} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        PREFIX "lib" OUTPUT_NAME "egom2p_${ARG_NAME}")
  target_link_libraries(${ARG_NAME} PRIVATE egom2p::framework ${ARG_LINK})
endfunction()
