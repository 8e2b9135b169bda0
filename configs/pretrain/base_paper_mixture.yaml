# EgoM2P pretraining at the paper's size (base.yaml) on the paper's data mixture
# (configs/data/egom2p_paper.yaml) over the official token shards, read in place.
#   egom2p train --config configs/pretrain/base_paper_mixture.yaml --set pretrain.tokens=/data/main_model_token
base: [base.yaml, ../data/egom2p_paper.yaml]
out: runs/pretrain/base_paper_mixture
