#pragma once
// Count literals in configs: "50M", "1.5B", "2k", "400B", plain integers and "1e6".

#include <cstdint>
#include <optional>
#include <string_view>

namespace egom2p {

/// Parses an integer count with an optional decimal suffix k/K (1e3), M (1e6), B or G (1e9),
/// T (1e12). Returns nullopt for anything else, including a value that is not a whole number
/// ("1.5k" is 1500, "1.2345k" is not) or does not fit in int64.
std::optional<int64_t> parse_count(std::string_view text);

/// A real number with the same optional suffixes ("2.5e-5", "10B").
std::optional<double> parse_real(std::string_view text);

}  // namespace egom2p
