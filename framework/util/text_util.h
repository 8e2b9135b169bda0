#pragma once
// Small string helpers: did-you-mean suggestions and joins for error messages, number cells.

#include <string>
#include <string_view>
#include <vector>

namespace egom2p {

/// Levenshtein distance (insert, delete, substitute; adjacent swap counts 1).
int edit_distance(std::string_view a, std::string_view b);

/// The closest candidate within a distance that scales with the word, or "" when none is close.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

/// "; did you mean 'x'?" or "" (ready to append to a message).
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

std::string join(const std::vector<std::string>& items, std::string_view separator);
/// Pieces between separators ("a,,b" -> a, "", b); one piece for a string without any.
std::vector<std::string> split_string(const std::string& text, char separator);
/// Without leading and trailing whitespace.
std::string trim(const std::string& text);

/// Parses a whole cell as a number (strtod: "nan", "inf", exponents); false for an empty cell,
/// trailing text or an out-of-range value.
bool parse_number(const std::string& cell, double& out);
/// "name=value" split at the first '=': false unless both sides are non-empty.
bool split_named_value(const std::string& entry, std::string& name, std::string& value);
/// "name=value" entries of config lists (eval.target_cfg, model.loss_weights): the name trimmed
/// and non-empty, the value a parse_number. False otherwise.
bool parse_named_number(const std::string& entry, std::string& name, double& value);

}  // namespace egom2p
