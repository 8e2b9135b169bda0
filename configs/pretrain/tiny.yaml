# EgoM2P pretraining, CPU size (profile tiny, design.md §1.1): D 256, 4 + 4 layers, 4 heads,
# budgets 128 / 128 tokens, bf16 autocast. On the token database of configs/tokenize/synth.yaml.
# Three settings differ from the paper's, for a CPU budget of minutes (docs/results.md): token
# embeddings N(0, 1) with untied heads (at N(0, 0.02) the fixed positions swamp the token
# content), budgets of 128 (twice the steps per minute), and the mimetic attention start.
#   egom2p train --config configs/pretrain/tiny.yaml [--resume]
base: ../default.yaml
out: runs/pretrain/tiny
model:
  dim: 256
  encoder_layers: 4
  decoder_layers: 4
  heads: 4
  mlp: swiglu
  tie_heads: false
  token_embedding_std: 1.0
  attention_init: mimetic
sampler:
  input_budget: 128
  target_budget: 128
  alphas: [0.01, 0.1, 1.0, 10.0]
  dataset_weighting: size
pretrain:
  tokens: runs/tokens
  precision: bf16
  val_batches: 8
train:
  steps: 700             # ~0.53 s per step on 2 cores: ~6.5 min
  batch_size: 32
  base_lr: 0.004          # lr = base_lr * 32 / 256 = 5e-4
  warmup_steps: 60
  beta1: 0.9
  beta2: 0.99
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 10
  val_every: 350
  checkpoint_every: 100
