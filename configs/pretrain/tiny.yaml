# EgoM2P pretraining, CPU size (profile tiny, DESIGN 1.1): D 256, 4 + 4 layers, 4 heads,
# budgets 256 / 256 tokens, bf16 autocast. On the token database of configs/tokenize/synth.yaml.
#   egom2p train --config configs/pretrain/tiny.yaml [--resume]
base: ../default.yaml
out: runs/pretrain/tiny
model:
  dim: 256
  encoder_layers: 4
  decoder_layers: 4
  heads: 4
  mlp: swiglu
  tie_heads: true
sampler:
  input_budget: 256
  target_budget: 256
  alphas: [0.01, 0.1, 1.0, 10.0]
  dataset_weighting: size
pretrain:
  tokens: runs/tokens
  precision: bf16
  val_batches: 8
train:
  steps: 400             # ~1.5 s per step on 2 cores: ~10 min
  batch_size: 32
  base_lr: 0.004          # lr = base_lr * 32 / 256 = 5e-4
  warmup_steps: 30
  beta1: 0.9
  beta2: 0.99
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 10
  val_every: 200
  checkpoint_every: 100
