# RGB video tokenizer at the paper's size (design.md §5.2: Cosmos DV4x8x8, 16 x 256 x 256 ->
# 5 x 32 x 32 tokens of 64000 FSQ codes; ~46M encoder / ~66M decoder parameters). GPU-sized.
# With Cosmos' released TorchScript pair instead of training:
#   --set modalities.rgb.tokenizer.torchscript_encoder=encoder.jit
#   --set modalities.rgb.tokenizer.torchscript_decoder=decoder.jit
base: rgb_tiny.yaml
profile: base
out: runs/tokenizers/rgb
train:
  batch_size: 64
  base_lr: 4e-4         # lr = 1e-4 at batch 64
  steps: 200000
  warmup_steps: 2000
