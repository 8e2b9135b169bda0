# Camera tokenizer, CPU size (profile tiny): a small Transformer VQ-VAE on the curated clips.
#   egom2p tokenizer train --config configs/tokenizers/cam_tiny.yaml
#   egom2p tokenizer eval  --config configs/tokenizers/cam_tiny.yaml
base: ../default.yaml
out: runs/tokenizers/cam_tiny
tokenizer:
  modality: cam
  clips: runs/clips
train:
  steps: 2000
  batch_size: 64
  base_lr: 0.0008       # lr = base_lr * 64 / 256 = 2e-4
  warmup_steps: 100
  beta1: 0.9
  beta2: 0.95
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 50
  val_every: 500
  checkpoint_every: 500
