# The paper's pretraining data mixture (the official cfgs/default/egom2p/data/ego/main/
# mix_mod4_all2all_2048.yaml with its alphas_mixture/main/mix_mod4_all2all_uni.yaml), for
# pretraining configs to take as a base (configs/pretrain/base_paper_mixture.yaml does):
# - budgets 2048 input / 2048 target tokens for every dataset (the official num_input_tokens /
#   num_target_tokens, the same for all eight);
# - a mixture of symmetric Dirichlets with alpha 0.01, 0.1, 1, 10, equally likely, for every
#   modality as input and as target;
# - the datasets drawn by the official sampling weights (egoexo 49 %, holoassist 38 %, ...);
# - HOT3D-Quest's grey rgb an input only (its in_domains rgb-depth-cam, out_domains depth-cam);
#   the other datasets give each modality they have both ways, and a dataset without a
#   modality (egogen's gaze) has none of it.
# `pretrain.tokens` is the folder of the official token shards, <modality>/<dataset>/token/*.tar
# (the official data_path's main_model_token/), or a database imported from them.
pretrain:
  tokens: runs/official_tokens
sampler:
  input_budget: 2048
  target_budget: 2048
  alphas: [0.01, 0.1, 1.0, 10.0]
  alpha_weights: [1.0, 1.0, 1.0, 1.0]
  dataset_weights:
    - holoassist=0.38306649
    - egogen=0.08044809
    - egoexo=0.49349421
    - h2o=0.00309295
    - taco=0.00781087
    - arctic=0.00586797
    - hot3d_quest=0.01568063
    - hot3d_aria=0.01053879
  dataset_domains:
    - hot3d_quest=rgb+depth+cam->depth+cam
