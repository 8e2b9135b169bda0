# Synthetic egocentric recordings for the demo, tests and benchmarks (design.md §4.3):
#   egom2p synth --config configs/synth/default.yaml --out runs/synth
# writes runs/synth/<variant>/<recording>/ in the generic layout; then
#   egom2p curate --config configs/curate/synth.yaml
# Sized for the demo: 46 recordings, 1620 s at 30 FPS -> ~800 clips of 2 s at 64 x 64 (the
# tokenizers need that much motion and imagery to generalize to held-out recordings).
# Rendering is 80 x 64 (curation crops the 64 x 64 clip); see base.yaml for 256 x 256.
base: ../default.yaml
out: runs/synth
synth:
  width: 80
  height: 64
  fps: 30
  hfov_deg: 80
  crf: 12
  workers: 0          # 0 = runtime.threads
  resume: true
  full:    {recordings: 24, seconds: 40}                 # rgb, depth, gaze, cam
  nogaze:  {recordings: 8, seconds: 30, gaze: false}     # rgb, depth, cam
  nodepth: {recordings: 8, seconds: 30, depth: false}    # rgb, gaze, cam
  noisy:   {recordings: 6, seconds: 30, noisy_depth: true}  # Kinect-like depth
