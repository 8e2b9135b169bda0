# The paper's four benchmark tasks on the synthetic validation split (design.md §11), beside the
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
  target_cfg: [cam=1.0, gaze=1.0]  # the streams at guidance 1: the demo's model reads them too weakly for more (docs/results.md)
  temperature: 0.01
  top_p: 0.8
  sequence_samples: 16  # gaze / cam: the mean of 16 draws (at sample_temperature 1), which squared errors reward
  video_samples: 1      # depth / rgb: one decode
  precision: bf16       # the model under bf16 autocast while decoding, as in pretraining
  metric_networks: []  # learned metrics' TorchScript networks as metric=path, e.g. [fvd=i3d.pt, lpips=lpips.pt]
