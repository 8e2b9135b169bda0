# Gaze tokenizer, CPU size (profile tiny); masked reconstruction (only valid samples count).
#   egom2p tokenizer train --config configs/tokenizers/gaze_tiny.yaml
base: cam_tiny.yaml
out: runs/tokenizers/gaze_tiny
tokenizer:
  modality: gaze
modalities:
  gaze:
    tokenizer:
      normalize: true        # x, y standardized (val MSE 9.9e-4 -> 7.4e-4 at 600 steps)
      velocity_weight: 0.0   # saccades are jumps; the velocity term did not help (8.3e-4)
train:
  steps: 9600            # ~12.4 min on 2 cores (12.9 steps/s in bf16 with checkpoints)
