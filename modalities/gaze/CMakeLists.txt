egom2p_add_modality(NAME gaze
  SRCS gaze_modality.cpp gaze_metrics.cpp
  LINK egom2p_models egom2p_data)
