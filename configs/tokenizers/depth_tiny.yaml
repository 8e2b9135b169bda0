# Depth video tokenizer, CPU size (profile tiny): per-clip normalized inverse depth, 1 channel
# (`modalities.depth.tokenizer.input_channels: 3` replicates it as EgoM2P does); invalid pixels
# are excluded from the loss. Evaluated as AbsRel / delta<1.25 after per-clip scale and shift.
#   egom2p tokenizer train --config configs/tokenizers/depth_tiny.yaml
base: rgb_tiny.yaml
out: runs/tokenizers/depth_tiny
tokenizer:
  modality: depth
train:
  steps: 1400           # 1 channel: cheaper than rgb (~0.86 s/step in fp32, 0.43 in bf16)
  val_every: 700
