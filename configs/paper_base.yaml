# The paper's sizes (design.md §1.1): 256x256 video, 64000-code FSQ, ViT-B tokenizers.
# For GPU users: egom2p ... --config configs/paper_base.yaml --set runtime.device=cuda
base: default.yaml
profile: base
