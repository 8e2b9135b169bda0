# The demo's camera tokenizer: cam_tiny.yaml with tokens that code the camera's motion from frame
# to frame instead of its pose relative to the clip's first frame (docs/tokenizers.md, "What a
# camera token codes"). A model that draws its 30 camera tokens in one step then draws one
# continuous trajectory, where pose tokens' draws jump between trajectories (docs/results.md).
#   egom2p tokenizer train --config configs/tokenizers/cam_tiny_motion.yaml
base: cam_tiny.yaml
out: runs/tokenizers/cam_tiny_motion
modalities:
  cam:
    token_coding: motion
    tokenizer:
      velocity_weight: 0.0   # on motions it weighs their changes, which a walk has little of: val ATE 0.098 m at 1.0, 0.0385 at 0 (1400 steps)
