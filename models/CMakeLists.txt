egom2p_add_library(NAME models UNITY 8
  SRCS
    attention.cpp
    causal_conv3d.cpp
    cosine_quantizer.cpp
    cosmos_layers.cpp
    cosmos_network.cpp
    cosmos_tokenizer.cpp
    egom2p_generator.cpp
    egom2p_model.cpp
    official_cosmos.cpp
    official_egom2p.cpp
    official_vqvae.cpp
    fsq_quantizer.cpp
    cell_codec.cpp
    haar_patcher.cpp
    modality_bases.cpp
    sequence_vqvae.cpp
    sincos_posemb.cpp
    ssim.cpp
    tokenizer_configs.cpp
    torchscript_tokenizer.cpp
    torchscript_util.cpp
    transformer_layers.cpp
    video_tokenizer.cpp
  LINK egom2p_framework torch
  TORCH_PCH)
