# Depth video tokenizer at the paper's size: the RGB network on depth replicated to 3 channels.
base: rgb.yaml
out: runs/tokenizers/depth
tokenizer:
  modality: depth
