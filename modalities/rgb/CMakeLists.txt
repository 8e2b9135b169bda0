egom2p_add_modality(NAME rgb
  SRCS rgb_modality.cpp rgb_metrics.cpp feature_metrics.cpp
  LINK egom2p_models egom2p_data)
