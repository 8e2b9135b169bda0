# Curate recordings in the `generic` layout (docs/data-format.md) into 2 s clips:
#   egom2p curate --config configs/curate/generic.yaml --set curate.input=path/to/recordings
# Clips go to <out>/<curate.dataset>/<split>/<clip_id>/ (design.md §4.1); the clip size comes from
# the profile (tiny: 64 x 64, base: 256 x 256) or modalities.rgb.height/width.
base: ../default.yaml
out: runs/clips
curate:
  adapter: generic
  input: ""             # dataset root: one folder per recording (or a single recording)
  dataset: generic
  stride_s: 2.0         # 2: back-to-back clips; 1: half overlap
  val_fraction: 0.1     # of recordings, never of clips: a recording is in one split only
  test_fraction: 0.0
  workers: 0            # recordings in parallel; 0 = runtime.threads
  resume: true          # finished clips are skipped
