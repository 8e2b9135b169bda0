#pragma once
// Name -> factory registries for plugins (STYLE 2, Registries). A registry is a function-local
// static in libegom2p_framework.so, so in-tree libraries and dlopen'ed plugins share one.
// Registration never throws (it runs during static init); check() reports duplicates and bad
// names at CLI start.

#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace egom2p {

/// The shared object (library or plugin) that holds `address`, via dladdr; "?" if unknown.
std::string shared_object_of(const void* address);

/// Whether a registry name is well formed: [a-z0-9_]+.
bool is_valid_registry_name(const std::string& name);

/// `T` declares `static constexpr const char* kRegistryName` ("modality"), used in messages.
template <class T, class... Args>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<T>(Args...)>;
  struct Entry {
    std::string name;
    std::string help;    // one line shown by listings
    std::string origin;  // shared object that registered it
    Factory factory;
  };

  /// The process-wide registry for T (instantiated in T's framework .cpp).
  static Registry& global();

  void add(std::string name, std::string help, Factory factory, const void* anchor) noexcept {
    try {
      std::string origin = shared_object_of(anchor);
      if (!is_valid_registry_name(name)) {
        problems_.push_back(
            fmt::format("{} name '{}' (from {}) must match [a-z0-9_]+", T::kRegistryName, name, origin));
        return;
      }
      if (const Entry* prior = find(name)) {
        problems_.push_back(
            fmt::format("{} '{}' registered twice: by {} and by {}", T::kRegistryName, name, prior->origin, origin));
        return;
      }
      entries_.push_back({std::move(name), std::move(help), std::move(origin), std::move(factory)});
    } catch (...) {
      problems_.emplace_back("out of memory while registering a plugin");
    }
  }

  /// Throws egom2p::Error listing every duplicate or malformed registration.
  void check() const {
    if (!problems_.empty()) throw Error(join(problems_, "; "));
  }

  const Entry* find(const std::string& name) const {
    for (const auto& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }

  const Entry& at(const std::string& name) const {
    if (const Entry* e = find(name)) return *e;
    const auto known = names();
    throw UsageError(fmt::format("unknown {} '{}'{}; registered: {}", T::kRegistryName, name, did_you_mean(name, known),
                                 known.empty() ? "none" : join(known, ", ")));
  }

  std::unique_ptr<T> create(const std::string& name, Args... args) const {
    return at(name).factory(std::forward<Args>(args)...);
  }

  bool contains(const std::string& name) const { return find(name) != nullptr; }

  /// Registered names, sorted.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    std::sort(out.begin(), out.end());
    return out;
  }

  /// Entries sorted by name.
  std::vector<const Entry*> entries() const {
    std::vector<const Entry*> out;
    for (const auto& e : entries_) out.push_back(&e);
    std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->name < b->name; });
    return out;
  }

 private:
  std::vector<Entry> entries_;
  std::vector<std::string> problems_;
};

// Out of class (so not inline): each registry's static lives where it is explicitly
// instantiated, in libegom2p_framework.so.
template <class T, class... Args>
Registry<T, Args...>& Registry<T, Args...>::global() {
  static Registry registry;
  return registry;
}

/// A static object whose construction registers a factory; `this` tells the registering DSO.
template <class T, class... Args>
class Registrar {
 public:
  Registrar(const char* name, const char* help, typename Registry<T, Args...>::Factory factory) {
    Registry<T, Args...>::global().add(name, help, std::move(factory), this);
  }
};

}  // namespace egom2p

#define EGOM2P_REGISTRY_CONCAT_(a, b) a##b
#define EGOM2P_REGISTRY_CONCAT(a, b) EGOM2P_REGISTRY_CONCAT_(a, b)
