egom2p_add_modality(NAME depth
  SRCS depth_modality.cpp
  LINK egom2p_models egom2p_data)
