modalities:
  gaze:
    tokenizer:
      codebook_size: 12X
