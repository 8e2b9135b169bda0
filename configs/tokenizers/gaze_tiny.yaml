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
      codebook_updates_until: 0.9  # codes moved and re-seeded at lr ~0 cost 14 % (val MSE 3.9e-4 at step 9000, 4.5e-4 at 9600)
train:
  base_lr: 0.002         # lr = 5e-4: gaze prefers it (MSE after 3000 steps: 4.6e-4 at 2.5e-4 and 5e-4, 5.0e-4 at 1e-3, 6.6e-4 at 4e-3)
  steps: 9600            # ~12.4 min on 2 cores (12.9 steps/s in bf16 with checkpoints)
