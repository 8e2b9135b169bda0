#include "pipeline/clip_metrics.h"

#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>

using namespace egom2p;
using namespace egom2p::pipeline;
using Catch::Matchers::Contains;

namespace {
// A gaze clip `id` under root/walks/val whose points are all (x, 0.5).
void write_gaze_clip(const std::filesystem::path& root, const std::string& id, double x) {
  ClipMeta meta;
  meta.dataset = "walks";
  meta.split = "val";
  meta.clip_id = id;
  ClipWriter w(root, meta);
  const at::Tensor points = at::stack({at::full({60}, x), at::full({60}, 0.5)}, 1);
  ModalityRegistry::global().create("gaze")->write(w, {points, at::ones({60}, at::kBool)});
  w.commit();
}
}  // namespace

TEST_CASE("clip metrics: clips paired by id, scored each and together", "[unit][pipeline]") {
  test::TempDir gt, pred;
  write_gaze_clip(gt.path(), "a", 0.5);
  write_gaze_clip(gt.path(), "b", 0.5);
  write_gaze_clip(gt.path(), "only_gt", 0.5);
  write_gaze_clip(pred.path(), "a", 0.6);  // off by 0.1 in x: mse_x 0.01
  write_gaze_clip(pred.path(), "b", 0.8);  // off by 0.3: mse_x 0.09
  const auto gaze = ModalityRegistry::global().create("gaze");
  const std::string gt_root = (gt.path() / "walks" / "val").string(),
                    pred_root = (pred.path() / "walks" / "val").string();
  const ClipMetrics m = compare_clip_folders(*gaze, {gt_root, pred_root, {}});
  REQUIRE(m.clips == std::vector<std::string>{"a", "b"});
  CHECK(m.each[0].at("mse_x") == Approx(0.01).epsilon(1e-5));
  CHECK(m.each[1].at("mse_x") == Approx(0.09).epsilon(1e-5));
  CHECK(m.each[1].at("mse_y") == Approx(0).margin(1e-12));
  CHECK(m.mean.at("mse_x") == Approx(0.05).epsilon(1e-5));  // the same frame count in each
  // One clip on each side: compared whatever their ids.
  const ClipMetrics one = compare_clip_folders(*gaze, {gt_root + "/only_gt", pred_root + "/b", {}});
  CHECK(one.mean.at("mse_x") == Approx(0.09).epsilon(1e-5));
}

TEST_CASE("clip metrics: what is refused, and why", "[unit][pipeline]") {
  test::TempDir gt, pred;
  write_gaze_clip(gt.path(), "a", 0.5);
  write_gaze_clip(pred.path(), "z", 0.5);
  write_gaze_clip(pred.path(), "y", 0.5);
  const auto gaze = ModalityRegistry::global().create("gaze");
  const std::string gt_root = (gt.path() / "walks" / "val").string(),
                    pred_root = (pred.path() / "walks" / "val").string();
  CHECK_THROWS_WITH(compare_clip_folders(*gaze, {gt_root, pred_root, {}}), Contains("no clip ids in common"));
  CHECK_THROWS_AS(compare_clip_folders(*gaze, {gt_root + "/missing", pred_root, {}}), IoError);
  CHECK_THROWS_WITH(compare_clip_folders(*gaze, {gt.path().string(), pred_root, {}}),
                    Contains("neither a clip folder (meta.yaml) nor a folder of clip folders"));
  const auto depth = ModalityRegistry::global().create("depth");
  CHECK_THROWS_WITH(compare_clip_folders(*depth, {gt_root + "/a", pred_root + "/z", {}}),
                    Contains("/a: the clip has no depth"));
  CHECK_THROWS_WITH(parse_metric_networks(*gaze, {"fvd=i3d.pt"}), Contains("gaze has no such metric (it has: none)"));
  CHECK_THROWS_WITH(parse_metric_networks(*gaze, {"fvd"}), Contains("expected metric=path"));
  const auto rgb = ModalityRegistry::global().create("rgb");
  CHECK(parse_metric_networks(*rgb, {"fvd=i3d.pt"}).at("fvd") == "i3d.pt");
}
