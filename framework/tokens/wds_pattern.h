#pragma once
// The official mixture's `data_path`s: `<root>/[rgb,depth,cam]/<dataset>/token/shard-{000000..000040}.tar`,
// a modality list in square brackets and brace expansion (Python's braceexpand, which the official
// loader uses) for the shard numbers.

#include <string>
#include <vector>

namespace egom2p {

/// braceexpand's expansion: `{a,b}` alternatives and `{000..040}` integer ranges (zero-padded to
/// the wider bound when either bound has a leading zero; descending when the first is larger),
/// groups expanded left to right. UsageError naming the pattern on unbalanced or nested braces.
std::vector<std::string> brace_expand(const std::string& pattern);

/// Whether `s` is a pattern (has a `[` list or a `{` group) rather than a folder.
bool is_data_path_pattern(const std::string& s);

struct WdsDataPath {
  std::string dataset;                           // the path part after the [..] list
  std::vector<std::string> modalities;           // the [..] list
  std::vector<std::vector<std::string>> shards;  // per modality: its shard files, in order
};

/// UsageError naming the pattern when it has no `[modality,...]` part followed by a dataset folder.
WdsDataPath parse_data_path(const std::string& pattern);

}  // namespace egom2p
