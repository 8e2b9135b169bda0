# EgoM2P pretraining at the paper's size (Table "Pretraining settings"): D 768, 12 + 12 layers,
# 12 heads, SwiGLU, budgets 2048 / 2048, batch 1024, AdamW (0.9, 0.99), base lr 1e-4 (x batch /
# 256), wd 0.05, 400B tokens with 10B of warmup, bf16. Needs the base-profile token database.
#   egom2p train --config configs/pretrain/base.yaml
base: ../paper_base.yaml
out: runs/pretrain/base
model:
  dim: 768
  encoder_layers: 12
  decoder_layers: 12
  heads: 12
  mlp: swiglu
  tie_heads: true
sampler:
  input_budget: 2048
  target_budget: 2048
pretrain:
  tokens: runs/tokens_base
  precision: bf16
  total_tokens: 400B
  warmup_tokens: 10B
train:
  batch_size: 1024
  base_lr: 1.0e-4
  beta1: 0.9
  beta2: 0.99
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 100
  val_every: 10000
  checkpoint_every: 2000
