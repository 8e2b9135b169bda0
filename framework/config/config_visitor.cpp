#include "framework/config/config_visitor.h"

#include "framework/util/text_util.h"

#include <algorithm>
#include <cmath>

namespace egom2p {
namespace {

template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

template <class T>
std::string show(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    return "'" + v + "'";
  } else {
    return fmt::format("{}", v);
  }
}

}  // namespace

template <class T>
void FieldCheck<T>::fail(const std::string& message) const {
  throw ConfigError(where_, key_, present_ ? message : message + " (the default)");
}

template <class T>
template <class F>
void FieldCheck<T>::each(F f) const {
  if constexpr (is_vector<T>::value) {
    for (size_t i = 0; i < value_->size(); ++i) f((*value_)[i], fmt::format(" (item {})", i));
  } else {
    f(*value_, std::string());
  }
}

template <class T>
FieldCheck<T>& FieldCheck<T>::at_least(double lo) {
  if (!reader_) return *this;
  each([&](const auto& v, const std::string& where) {
    if constexpr (std::is_arithmetic_v<std::decay_t<decltype(v)>>) {
      if (static_cast<double>(v) < lo) fail(fmt::format("must be >= {}, got {}{}", lo, show(v), where));
    }
  });
  return *this;
}

template <class T>
FieldCheck<T>& FieldCheck<T>::at_most(double hi) {
  if (!reader_) return *this;
  each([&](const auto& v, const std::string& where) {
    if constexpr (std::is_arithmetic_v<std::decay_t<decltype(v)>>) {
      if (static_cast<double>(v) > hi) fail(fmt::format("must be <= {}, got {}{}", hi, show(v), where));
    }
  });
  return *this;
}

template <class T>
FieldCheck<T>& FieldCheck<T>::positive() {
  if (!reader_) return *this;
  each([&](const auto& v, const std::string& where) {
    if constexpr (std::is_arithmetic_v<std::decay_t<decltype(v)>>) {
      if (!(static_cast<double>(v) > 0)) fail(fmt::format("must be > 0, got {}{}", show(v), where));
    }
  });
  return *this;
}

template <class T>
FieldCheck<T>& FieldCheck<T>::one_of(const std::vector<std::string>& allowed) {
  if (!reader_) return *this;
  each([&](const auto& v, const std::string& where) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
        fail(fmt::format("must be one of {}, got {}{}{}", join(allowed, ", "), show(v), where,
                         did_you_mean(v, allowed)));
    }
  });
  return *this;
}

template <class T>
FieldCheck<T>& FieldCheck<T>::non_empty() {
  if (!reader_) return *this;
  if constexpr (is_vector<T>::value || std::is_same_v<T, std::string>) {
    if (value_->empty()) fail("must not be empty");
  }
  return *this;
}

template <class T>
FieldCheck<T>& FieldCheck<T>::required() {
  if (!reader_) return *this;
  if (!present_) throw ConfigError(where_, key_, "missing required key");
  return *this;
}

template class FieldCheck<int64_t>;
template class FieldCheck<double>;
template class FieldCheck<bool>;
template class FieldCheck<std::string>;
template class FieldCheck<std::vector<int64_t>>;
template class FieldCheck<std::vector<double>>;
template class FieldCheck<std::vector<std::string>>;

}  // namespace egom2p
