#pragma once
// Loads out-of-tree plugins (shared objects whose static registrars add modalities, adapters,
// config sections) from --plugin, the config key `plugins:`, or EGOM2P_PLUGINS (design.md §2).

#include <string>
#include <vector>

namespace egom2p {

/// dlopen's `path` once (by canonical path) and checks the registries it added to.
/// A missing file or a failed load is a UsageError naming the file and the loader's reason.
void load_plugin(const std::string& path);

/// Paths from EGOM2P_PLUGINS (colon-separated; empty entries ignored).
std::vector<std::string> plugins_from_environment();

/// Canonical paths of the plugins loaded so far, in load order.
std::vector<std::string> loaded_plugins();

/// Throws egom2p::Error when any framework registry saw a duplicate or malformed name.
void check_registries();

}  // namespace egom2p
