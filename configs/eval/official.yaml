# The official EgoM2P eval scripts' decoding (eval_model_rgb2cam.py, eval_model_rgb2gaze.py,
# eval_model_rgb2depth.py, eval_model_depth2rgb.py): ROAR with a linear token schedule; rgb->cam
# 3 steps, rgb->gaze 5, rgb->depth 3, depth->rgb 6; temperature 0.01, constant; guidance 2.0 on
# the conditioning modalities (cfg_grow_conditioning: one target, so only the inputs); top-p 0.8;
# one decode per clip with the official sampler's random draws, in fp32 as on their CPU path.
#   egom2p eval --config configs/eval/official.yaml --set eval.checkpoint=RUN --set eval.clips=CLIPS
base: ../paper_base.yaml
eval:
  tasks: [rgb->cam, rgb->gaze, rgb->depth, depth->rgb]
  target_steps: [cam=3, gaze=5, depth=3, rgb=6]
  schedule: linear
  cfg: 2.0
  temperature: 0.01
  top_p: 0.8
  top_k: 0
  sequence_samples: 1
  video_samples: 1
  sampling: official
  precision: fp32
