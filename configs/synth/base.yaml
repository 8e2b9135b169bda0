# The default synthetic dataset rendered for 256 x 256 clips (profile base):
#   egom2p synth --config configs/synth/base.yaml
#   egom2p curate --config configs/curate/synth.yaml --set profile=base --set curate.input=runs/synth_base
# Cost measured on 2 cores (egom2p bench synth): ~119 frames/s at 256 x 256, so these 15000
# frames (500 s at 30 FPS) take ~2.5 minutes at 320 x 256, against ~10 s at 80 x 64.
base: default.yaml
out: runs/synth_base
synth:
  width: 320
  height: 256
