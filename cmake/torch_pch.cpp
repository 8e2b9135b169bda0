// Translation unit that carries the shared precompiled <torch/torch.h> (cmake/egom2p_helpers.cmake).
