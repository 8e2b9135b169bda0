seed: 1
bogus: 3
