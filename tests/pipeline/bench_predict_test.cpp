#include "pipeline/bench_predict.h"

#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>

using namespace egom2p;
using Catch::Matchers::Contains;

TEST_CASE("bench predict: the first clip of the split with every modality the task needs", "[unit][pipeline]") {
  test::TempDir dir;
  const auto gaze = ModalityRegistry::global().create("gaze");
  const auto cam = ModalityRegistry::global().create("cam");
  const auto write = [&](const std::string& dataset, const std::string& split, const std::string& id, bool with_cam) {
    ClipMeta meta;
    meta.dataset = dataset, meta.split = split, meta.clip_id = id;
    ClipWriter w(dir.path(), meta);
    gaze->write(w, {at::full({60, 2}, 0.5), at::ones({60}, at::kBool)});
    const at::Tensor identity = at::tensor({1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f});  // 6D rotation + t
    if (with_cam) cam->write(w, {identity.expand({60, 9}).contiguous(), at::ones({60}, at::kBool)});
    w.commit();
  };
  write("a_walks", "val", "c0", false);
  write("b_rooms", "train", "c0", true);
  write("b_rooms", "val", "c2", true);
  write("b_rooms", "val", "c1", true);
  const ClipStore store(dir.path());
  CHECK(pipeline::first_clip_with(store, "val", {"gaze"}).meta().dataset == "a_walks");
  const Clip both = pipeline::first_clip_with(store, "val", {"gaze", "cam"});
  CHECK(both.meta().dataset == "b_rooms");
  CHECK(both.meta().clip_id == "c1");
  CHECK_THROWS_WITH(pipeline::first_clip_with(store, "val", {"gaze", "depth"}),
                    Contains(dir.path().string() + ": no clip of split 'val' has gaze, depth"));
}

TEST_CASE("eval tasks: parsed in order, with the modalities they read and predict", "[unit][pipeline]") {
  const pipeline::EvalTaskList l = pipeline::parse_eval_tasks({"rgb->cam", "rgb,depth->gaze"});
  REQUIRE(l.tasks.size() == 2);
  CHECK(l.tasks[1].target == "gaze");
  CHECK(l.modalities == std::vector<std::string>{"rgb", "cam", "rgb", "depth", "gaze"});
  CHECK(pipeline::parse_eval_tasks({}).tasks.empty());
  CHECK_THROWS_WITH(pipeline::parse_eval_tasks({"rgb->cam", "cam"}), Contains("eval task 'cam'"));
}
