# The demo's pretraining: the tiny model (tiny.yaml) with levers for gaze, the task the mixture
# does not learn to read by itself at this size: more of the samples and of the loss go to
# rgb->gaze (docs/results.md).
#   egom2p train --config configs/pretrain/demo.yaml --set pretrain.tokens=runs/demo/tokens
base: tiny.yaml
out: runs/pretrain/demo
sampler:
  tasks: [rgb->gaze, rgb->depth]   # beside the four Dirichlet concentrations (alpha_weights 1 each)
  task_weights: [4, 1]             # 4 / 9 and 1 / 9 of the samples
model:
  loss_weights: [gaze=4]
