# The rgb tokenizer of rgb_tiny.yaml with the cells network (a per-cell MLP codec,
# docs/tokenizers.md "The cells network"): it keeps each 8 x 8 cell's colour, which the conv
# network does not learn within the demo's minutes, at 0.11 s/step on 2 cores (bf16). L1 only.
#   egom2p tokenizer train --config configs/tokenizers/rgb_tiny_cells.yaml
# In the demo, with salient objects a token cell in size:
#   egom2p demo --out runs/demo_cells --set "demo.synth_set=[synth.salient_scale=2.5]" \
#     --set "demo.tokenizers=[tokenizers/rgb_tiny_cells.yaml,tokenizers/depth_tiny.yaml,tokenizers/gaze_tiny.yaml,tokenizers/cam_tiny.yaml]" \
#     --set "demo.tokenizer_steps=[1400,220,1400,1400]"
base: rgb_tiny.yaml
out: runs/tokenizers/rgb_tiny_cells
modalities:
  rgb:
    tokenizer:
      network: cells
      cell_hidden: 512
      ssim_weight: 0
train:
  steps: 1400           # ~2.5 min here; 24.0 dB on the demo's clips (220 steps: 22.1)
  warmup_steps: 140
