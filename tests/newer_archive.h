#pragma once
// A TorchScript archive re-packed with what a newer PyTorch (2.x) writes: another top folder, a
// higher file-format version, .data/ records, byteorder, extra files, and code this LibTorch could
// not compile. What the archive readers must ignore.
#include <string>

#include "framework/io/zip_archive.h"

namespace egom2p::test {

inline std::string repack_as_newer_torch(const std::string& path, const std::string& out) {
  const ZipReader old(path);
  ZipWriter newer;
  for (const ZipEntry& e : old.entries()) {
    const std::string name = e.name.substr(e.name.find('/') + 1);
    newer.add("archive/" + name, name == "version" ? std::string("10\n") : old.read(e));
  }
  newer.add("archive/.data/version", "3\n");
  newer.add("archive/.data/serialization_id", "1717401227000000000");
  newer.add("archive/byteorder", "little");
  newer.add("archive/extra/producer_info.json", "{\"torch\": \"2.4.0\"}");
  newer.add("archive/code/__torch__/future.py", "def forward(self, x):\n  return torch.ops.aten._future_op(x)\n");
  newer.write(out);
  return out;
}

}  // namespace egom2p::test
