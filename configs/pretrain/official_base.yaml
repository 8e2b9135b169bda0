# The released EgoM2P model's architecture (egom2p_base_12e_12d_swiglu_nobias of the official
# code): the paper's base pretraining with the official layout, whose weights import from and
# export to the official checkpoint-main.pth. Continue the release here:
#   egom2p import egom2p --checkpoint checkpoint-main.pth --out runs/official
#   egom2p train --config configs/pretrain/official_base.yaml --init runs/official
base: base.yaml
out: runs/pretrain/official_base
model:
  tie_heads: false     # a head of its own per modality (the official decoder's tied table)
  context_bias: true   # the official decoder_proj_context has a bias
