egom2p_add_modality(NAME depth
  SRCS depth_modality.cpp depth_metrics.cpp
  LINK egom2p_models egom2p_data opencv_imgcodecs)
