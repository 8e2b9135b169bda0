# The paper's four benchmark tasks on the synthetic validation split (DESIGN 11), beside the
# baselines: static camera, centre gaze, per-clip mean depth, the mean frame, the unconditional
# model, the model given another recording's input (eval.other_conditions: whether it reads its
# own), and the tokenizer's own reconstruction (the ceiling).
#   egom2p eval --config configs/eval/synth.yaml [--set eval.checkpoint=runs/pretrain/tiny]
base: ../default.yaml
eval:
  checkpoint: runs/pretrain/tiny
  split: val
  tasks: [rgb->cam, rgb->gaze, rgb->depth, depth->rgb]
  max_clips: 32
  batch: 8
  steps: 0            # 1 for gaze / cam, 6 for video
  cfg: 2.0
  target_cfg: [cam=3.0]  # chosen on unseen tuning clips (docs/tiny-model-findings.md): camera ATE 0.180 against 0.217 at cfg 2 (16 draws); depth was worse at 3
  temperature: 0.01
  top_p: 0.8
  sequence_samples: 16  # gaze / cam: the mean of 16 draws (at sample_temperature 1), which squared errors reward
  video_samples: 1      # depth / rgb: one decode
  precision: bf16       # the model under bf16 autocast while decoding, as in pretraining
  fvd_network: ""    # TorchScript I3D-like network: [B, T, 3, H, W] in [-1, 1] -> [B, F]
  lpips_network: ""  # TorchScript LPIPS: two [B, 3, H, W] in [-1, 1] -> [B]
