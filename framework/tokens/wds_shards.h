#pragma once
// The official EgoM2P token shards (its README_DATA.md, `egom2p/data/unified_datasets.py`): per
// modality and dataset, WebDataset tars of `<sample>.npz` members, each an `arr_0` array of one
// clip's tokens, the same sample names in the same order in every modality's shards:
//
//   <root>/<split>/<modality>/<dataset>/shard-000000.tar     1000 samples per shard
//   <root>/egom2p_manifest.yaml                             what export_wds read (tokenizers,
//                                                            splits, counts): import_wds makes
//                                                            the same database from it
//
// A mixture's `data_path` then names `<root>/train/[rgb,depth,cam]/<dataset>/shard-{000000..N}.tar`.
// Tokens are written as the official tokenizers save them: a sequence modality's [n] as int64
// (the camera / gaze VQ-VAE's torch tokens), a video modality's [t, h, w] as int32 (Cosmos).
// A dataset has a modality for every sample or not at all (then it has no folder for it).

#include "framework/tokens/token_manifest.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

/// `<root>/egom2p_manifest.yaml`.
std::string wds_manifest_path(const std::string& root);

struct WdsSummary {
  int64_t samples = 0, shards = 0;  // shards: tar files, all modalities together
};

/// Writes every split of a finished database as official shards under `root`. DataError naming
/// the dataset and modality when only some of a dataset's clips have a modality, or a clip id
/// that WebDataset would cut at a '.'.
WdsSummary export_wds(const std::string& db, const std::string& root, int64_t samples_per_shard = 1000);

struct WdsImportOptions {
  /// The tokenizers, when `root` has no egom2p_manifest.yaml (shards from the official pipeline):
  /// then `root` holds one split, `<root>/<modality>/<dataset>/*.tar`.
  std::vector<TokenModalityInfo> modalities;
  std::string split = "train";
  int64_t shard_clips = 4096;
};

/// Official shards into a token database at `db` (resuming one made from the same shards). Every
/// member is checked: DataError naming the shard and member for misaligned or missing samples, a
/// truncated tar, an .npz without `arr_0`, tokens of another shape or outside the codebook.
WdsSummary import_wds(const std::string& root, const std::string& db, const WdsImportOptions& options);
/// The same from several sources: one egom2p export, or folders of `<modality>/<dataset>/*.tar`
/// and mixture `data_path` patterns (wds_pattern.h; one dataset each, its shards as listed).
WdsSummary import_wds(const std::vector<std::string>& sources, const std::string& db, const WdsImportOptions& options);

}  // namespace egom2p
