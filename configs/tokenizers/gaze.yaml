# Gaze tokenizer at the paper's size and settings: base lr 5e-5 x batch / 256 (1e-4 at 512).
base: cam.yaml
out: runs/tokenizers/gaze
tokenizer:
  modality: gaze
train:
  base_lr: 5e-5
