# Curate the synthetic recordings of `egom2p synth --config configs/synth/default.yaml`:
#   egom2p curate --config configs/curate/synth.yaml
# Each variant folder (synth_full, synth_nogaze, ...) becomes a dataset of the clip store.
base: generic.yaml
out: runs/clips
curate:
  adapter: generic
  input: runs/synth
  input_holds_datasets: true
  val_fraction: 0.15
  stride_s: 0.5         # clips every 0.5 s (overlapping): 4x the training clips of the same recordings
