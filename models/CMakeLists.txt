egom2p_add_library(NAME models
  SRCS
    cosine_quantizer.cpp
    modality_bases.cpp
    sequence_vqvae.cpp
    sincos_posemb.cpp
    tokenizer_configs.cpp
  LINK egom2p_framework torch
  TORCH_PCH)
