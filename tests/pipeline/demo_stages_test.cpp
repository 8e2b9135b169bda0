// The demo's stage plan, built by the library without running the executable.
#include "tests/test_support.h"

#include "framework/clips/clip_store.h"
#include "framework/config/config.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "pipeline/demo_stages.h"

#include <ATen/ATen.h>

#include <algorithm>

using namespace egom2p;
using namespace egom2p::pipeline;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
const std::string kDemo = EGOM2P_SOURCE_DIR "/configs/demo.yaml";

std::vector<std::string> names(const DemoPlan& plan) {
  std::vector<std::string> out;
  for (const auto& s : plan.stages) out.push_back(s.name);
  return out;
}

const DemoStage& stage(const DemoPlan& plan, const std::string& name) {
  auto it = std::find_if(plan.stages.begin(), plan.stages.end(), [&](const DemoStage& s) { return s.name == name; });
  REQUIRE(it != plan.stages.end());
  return *it;
}

bool has_arg(const DemoStage& s, const std::string& arg) {
  return std::find(s.args.begin(), s.args.end(), arg) != s.args.end();
}
}  // namespace

TEST_CASE("the demo's plan: its stages in order, each modality's tokenizer, the database in the tokenizers' order",
          "[unit][pipeline]") {
  const Config config = load_config(kDemo, {"demo.stage_set=[runtime.threads=2]"});
  const DemoPlan plan = plan_demo(config, kDemo, /*quick=*/false, "/runs/demo");
  CHECK(plan.modalities == std::vector<std::string>{"rgb", "depth", "gaze", "cam"});
  CHECK(names(plan) == std::vector<std::string>{"synth",
                                                "curate",
                                                "synth_test",
                                                "curate_test",
                                                "tokenizer_rgb",
                                                "tokenizer_eval_rgb",
                                                "tokenizer_depth",
                                                "tokenizer_eval_depth",
                                                "tokenizer_gaze",
                                                "tokenizer_eval_gaze",
                                                "tokenizer_cam",
                                                "tokenizer_eval_cam",
                                                "tokenize",
                                                "pretrain",
                                                "eval",
                                                "predict_rgb-cam",
                                                "predict_rgb-gaze",
                                                "predict_rgb-depth",
                                                "predict_depth-rgb",
                                                "reconstruct"});
  CHECK(plan.clips == fs::path("/runs/demo/clips"));
  CHECK(has_arg(stage(plan, "tokenize"),
                "tokenize.tokenizers=[/runs/demo/tokenizers/rgb,/runs/demo/tokenizers/depth,"
                "/runs/demo/tokenizers/gaze,/runs/demo/tokenizers/cam]"));
  CHECK(stage(plan, "tokenize").reads ==
        std::vector<std::string>{"curate", "tokenizer_rgb", "tokenizer_depth", "tokenizer_gaze", "tokenizer_cam"});
  // demo.tokenizer_steps: rgb 440, the camera 1400; every stage but the clip's gets stage_set.
  CHECK(has_arg(stage(plan, "tokenizer_rgb"), "train.steps=440"));
  CHECK(has_arg(stage(plan, "tokenizer_cam"), "train.steps=1400"));
  CHECK(has_arg(stage(plan, "pretrain"), "runtime.threads=2"));
  CHECK(has_arg(stage(plan, "eval"), "eval.split=test"));  // the held-out test rooms
  const DemoStage& predict = stage(plan, "predict_depth-rgb");
  CHECK(predict.takes_clip);
  CHECK(predict.args == std::vector<std::string>{"predict", "--checkpoint", "/runs/demo/pretrain", "--target", "rgb",
                                                 "--conditions", "depth", "--out", "/runs/demo/predict/depth-rgb"});
  // --quick: a quarter of every step budget.
  const DemoPlan quick = plan_demo(config, kDemo, /*quick=*/true, "/runs/demo_quick");
  CHECK(has_arg(stage(quick, "tokenizer_rgb"), "train.steps=110"));
  CHECK(has_arg(stage(quick, "pretrain"), "train.steps=325"));
  CHECK(quick_folder("runs/demo/") == fs::path("runs/demo_quick"));
}

TEST_CASE("the demo's plan refuses tokenizers and predict tasks that do not fit", "[unit][pipeline]") {
  auto plan = [](std::vector<std::string> overrides) {
    return plan_demo(load_config(kDemo, overrides), kDemo, false, "/runs/x");
  };
  CHECK_THROWS_WITH(plan({"demo.tokenizers=[]", "demo.tokenizer_steps=[]"}),
                    Contains("demo.tokenizers: empty; list a tokenizer config per modality"));
  CHECK_THROWS_WITH(plan({"demo.predict_tasks=[rgb>cam]"}),
                    Contains("demo.predict_tasks: 'rgb>cam': expected conditions->target, e.g. rgb->cam"));
  CHECK_THROWS_WITH(plan({"demo.predict_tasks=[rgb->imu]"}),
                    Contains("'rgb->imu' names imu, which no tokenizer of demo.tokenizers codes (they code: rgb, "
                             "depth, gaze, cam)"));
  // Without held-out test rooms the benchmark runs on the val split of the training clips.
  const DemoPlan val = plan({"demo.test_synth_set=[]"});
  CHECK(has_arg(stage(val, "eval"), "eval.split=val"));
  CHECK(has_arg(stage(val, "eval"), "eval.clips=/runs/x/clips"));
  const std::vector<std::string> val_names = names(val);
  CHECK(std::count(val_names.begin(), val_names.end(), "synth_test") == 0);
}

TEST_CASE("the report's clip: the first validation clip with every modality of the demo", "[unit][pipeline]") {
  test::TempDir dir;
  const auto gaze = ModalityRegistry::global().create("gaze");
  for (const char* id : {"b", "a"}) {
    ClipMeta meta;
    meta.dataset = "walks";
    meta.split = "val";
    meta.clip_id = id;
    ClipWriter w(dir.path(), meta);
    gaze->write(w, {at::zeros({60, 2}), at::ones({60}, at::kBool)});
    w.commit();
  }
  CHECK(fs::path(pick_report_clip(dir.path(), {"gaze"})).filename() == "a");
  CHECK_THROWS_WITH(
      pick_report_clip(dir.path(), {"gaze", "cam"}),
      Contains(dir.path().string() + ": no validation clip with every modality (gaze, cam) to predict on"));
}
