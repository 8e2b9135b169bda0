# RGB video tokenizer, CPU size (profile tiny, design.md §1.1 / 5.2): 16 frames of 64 x 64 ->
# 5 x 8 x 8 tokens of FSQ [8, 5, 5, 5] = 1000 codes; a narrow Cosmos-DV network.
#   egom2p tokenizer train --config configs/tokenizers/rgb_tiny.yaml
#   egom2p tokenizer eval  --config configs/tokenizers/rgb_tiny.yaml
base: ../default.yaml
out: runs/tokenizers/rgb_tiny
# Encoding under bf16 autocast: tokenize twice as fast on this CPU, 99 % of the tokens equal to
# fp32's (depth_tiny.yaml inherits both sections). Written into the run's config.yaml, so
# tokenize, eval and predict all encode the same way.
modalities:
  rgb:
    tokenizer:
      encode_precision: bf16
  depth:
    tokenizer:
      encode_precision: bf16
tokenizer:
  modality: rgb
  train_precision: bf16   # the training forward under bf16 autocast: 1.8x the steps/s of fp32 here
  clips: runs/clips
  datasets: [synth_full, synth_nogaze, synth_nodepth, synth_noisy]
train:
  steps: 1000           # 19.5 min on 2 cores in fp32 (1.17 s/step); 0.72 s/step in bf16
  batch_size: 8
  base_lr: 0.032        # lr = base_lr * 8 / 256 = 1e-3
  warmup_steps: 50
  beta1: 0.9
  beta2: 0.95
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 50
  val_every: 500
  checkpoint_every: 500
