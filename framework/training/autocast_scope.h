#pragma once
// CPU bf16 autocast for one scope (LibTorch 1.13's at::autocast): matmuls and convolutions run
// in bf16, the rest as written. The previous state comes back on scope exit, also when the
// scope throws, so a caller's own autocast setting is never lost.

namespace egom2p {

class AutocastScope {
 public:
  /// bf16: autocast on for the scope; false: off for the scope (whatever the caller had).
  explicit AutocastScope(bool bf16);
  ~AutocastScope();
  AutocastScope(const AutocastScope&) = delete;
  AutocastScope& operator=(const AutocastScope&) = delete;

 private:
  bool previous_;
};

}  // namespace egom2p
