# The demo's pretraining: the tiny model (tiny.yaml) with S14's gaze levers. Gaze is the one task
# the mixture does not read by itself: its tokens are a pointer problem for a model this small
# (docs/tiny-model-findings.md, S29), and the levers give it more of the samples and of the loss.
# On the demo's 8x rooms they make rgb->gaze beat the unconditional model and centre gaze on the
# 48 test rooms (S34, S35), at the camera's cost unless its tokens code motion (S35).
#   egom2p train --config configs/pretrain/demo.yaml --set pretrain.tokens=runs/demo/tokens
base: tiny.yaml
out: runs/pretrain/demo
sampler:
  tasks: [rgb->gaze, rgb->depth]   # beside the four Dirichlet concentrations (alpha_weights 1 each)
  task_weights: [4, 1]             # 4 / 9 and 1 / 9 of the samples
model:
  loss_weights: [gaze=4]
