modalities:
  rgb:
    tokenizer:
      fsq_levels: [8, 1, 5]
