# Gaze tokenizer, CPU size (profile tiny); masked reconstruction (only valid samples count).
#   egom2p tokenizer train --config configs/tokenizers/gaze_tiny.yaml
base: cam_tiny.yaml
out: runs/tokenizers/gaze_tiny
tokenizer:
  modality: gaze
