# Camera tokenizer at the paper's size and settings (design.md §5.1, paper Table "tokenizer
# settings"): ViT-B encoder/decoder (12 blocks, 768), 256 x 32 codebook, AdamW (0.9, 0.95),
# wd 0.05, base lr 2.5e-5 x batch / 256, cosine, warmup, clip 1, fp32. GPU-sized.
base: cam_tiny.yaml
profile: base
out: runs/tokenizers/cam
train:
  batch_size: 512
  base_lr: 2.5e-5
  steps: 100000
  warmup_steps: 5000
