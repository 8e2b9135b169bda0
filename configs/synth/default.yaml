# Synthetic egocentric recordings for the demo, tests and benchmarks (DESIGN 4.3):
#   egom2p synth --config configs/synth/default.yaml --out runs/synth
# writes runs/synth/<variant>/<recording>/ in the generic layout; then
#   egom2p curate --config configs/curate/synth.yaml
# Sized for the demo: 19 recordings, 500 s at 30 FPS -> ~250 clips of 2 s at 64 x 64.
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
  full:    {recordings: 8, seconds: 30}                  # rgb, depth, gaze, cam
  nogaze:  {recordings: 4, seconds: 30, gaze: false}     # rgb, depth, cam
  nodepth: {recordings: 4, seconds: 20, depth: false}    # rgb, gaze, cam
  noisy:   {recordings: 3, seconds: 20, noisy_depth: true}  # Kinect-like depth
