modalities:
  gzae:
    frames: 30
