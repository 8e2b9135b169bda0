egom2p_add_modality(NAME cam
  SRCS cam_modality.cpp cam_metrics.cpp cam_motion_coding.cpp
  LINK egom2p_models egom2p_data)
