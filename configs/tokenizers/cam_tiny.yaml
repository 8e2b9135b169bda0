# Camera tokenizer, CPU size (profile tiny): a small Transformer VQ-VAE on the curated clips.
#   egom2p tokenizer train --config configs/tokenizers/cam_tiny.yaml
#   egom2p tokenizer eval  --config configs/tokenizers/cam_tiny.yaml
base: ../default.yaml
out: runs/tokenizers/cam_tiny
tokenizer:
  modality: cam
  clips: runs/clips     # egom2p curate --config configs/curate/synth.yaml (stride_s 0.5 gives 4x the clips)
  datasets: [synth_full, synth_nogaze, synth_nodepth, synth_noisy]   # synthetic only
  train_precision: bf16   # the forward under bf16 autocast (quantizer and losses fp32): 2.4x the fp32 steps/s here
modalities:
  cam:
    tokenizer:
      normalize: false       # per-channel standardization over-weights the near-constant rotation entries
      velocity_weight: 1.0   # frame-to-frame differences: jitter is what RTE / RRE see (RRE 2.5 -> 1.95 deg at 1000 steps)
      codebook_updates_until: 0.9  # the last tenth fits encoder and decoder to a frozen codebook (docs/tokenizers.md)
train:
  steps: 9000           # ~13 min on 2 cores alone (11000 steps took 15.2 min: 11-12 steps/s in bf16 with checkpoints and validation)
  batch_size: 64
  base_lr: 0.016        # lr = base_lr * 64 / 256 = 4e-3 (ATE after 3000 steps: 0.038 at 1e-3, 0.034 at 2e-3, 0.032 at 4e-3, 0.037 at 8e-3)
  warmup_steps: 200
  beta1: 0.9
  beta2: 0.95
  weight_decay: 0.05
  clip_grad: 1.0
  log_every: 50
  val_every: 3000
  checkpoint_every: 500
