#pragma once
// The fuzzer's own seeds: small valid files of each text format and token-database files made by
// the project's writers, so that the fuzz run needs nothing outside the repository.

#include <string>

namespace egom2p::fuzz {

/// A valid file of `kind` (written through `scratch`, a file path the seed may use).
std::string builtin_seed(const std::string& kind, const std::string& scratch);

/// The data.pkl of a torch.save archive (`archive`: its bytes).
std::string pickle_of(const std::string& archive, const std::string& scratch);

}  // namespace egom2p::fuzz
