// write -> read of every built-in modality through its plugin (design.md §4.1 files).
#include "framework/clips/clip_dataset.h"
#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <fmt/format.h>

#include <cmath>

using namespace egom2p;
using Catch::Matchers::Contains;

namespace {

ClipMeta meta_for(const std::string& id) {
  ClipMeta m;
  m.dataset = "test";
  m.split = "val";
  m.clip_id = id;
  m.intrinsics = PinholeIntrinsics{50, 50, 31.5, 31.5, 64, 64};
  return m;
}

Clip write_one(const test::TempDir& dir, const std::string& modality, const ClipSignal& signal, ClipMeta meta) {
  auto m = ModalityRegistry::global().create(modality);
  ClipWriter w(dir.path(), std::move(meta));
  m->write(w, signal);
  w.commit();
  return Clip::open(w.final_dir());
}

}  // namespace

TEST_CASE("rgb clip I/O: [16,3,64,64] in [-1,1] within H.264 tolerance", "[unit][clip_io]") {
  test::TempDir dir;
  at::manual_seed(0);
  // Smooth content (what video codecs are built for) plus a moving edge.
  const at::Tensor y = at::linspace(-1, 1, 64).view({1, 1, 64, 1});
  const at::Tensor x = at::linspace(-1, 1, 64).view({1, 1, 1, 64});
  const at::Tensor f = at::arange(16).view({16, 1, 1, 1}).to(at::kFloat) / 16;
  const std::vector<int64_t> full{16, 1, 64, 64};
  at::Tensor values =
      at::cat({(x + f + y * 0).sin().expand(full), y.expand(full) * 0.8, ((x * y - f).cos() - 0.5).expand(full)}, 1)
          .clamp(-1, 1)
          .contiguous();
  const Clip clip = write_one(dir, "rgb", {values, {}}, meta_for("rgb"));
  CHECK(clip.entry("rgb").file == "rgb.mp4");
  CHECK(clip.entry("rgb").frames == 16);
  const ClipSignal back = ModalityRegistry::global().create("rgb")->read(clip);
  REQUIRE(back.values.sizes() == at::IntArrayRef({16, 3, 64, 64}));
  const double mae = (back.values - values).abs().mean().item<double>();
  CHECK(mae < 0.02);  // ~2.5 grey levels
  CHECK(back.valid.all().item<bool>());
}

TEST_CASE("depth clip I/O is bit-exact in its 16-bit codes, mask kept", "[unit][clip_io]") {
  test::TempDir dir;
  at::manual_seed(1);
  // Values on the code grid, so that the round trip is exact.
  const at::Tensor codes = at::randint(1, 65536, {16, 1, 64, 64}, at::kLong);
  const at::Tensor values = (codes - 1).to(at::kDouble).mul(2.0 / 65534).sub(1).to(at::kFloat);
  const at::Tensor valid = at::rand({16, 1, 64, 64}) > 0.1;
  auto depth = ModalityRegistry::global().create("depth");
  {  // a range that is not 0 <= inv_min <= inv_max is refused
    ClipWriter w(dir.path(), meta_for("reversed"));
    CHECK_THROWS_WITH(depth->write(w, {values, valid, at::tensor({3.0, 0.2}, at::kDouble)}),
                      Contains("need 0 <= inv_min <= inv_max, got 3 and 0.2"));
  }
  {  // a range of another size
    ClipWriter w(dir.path(), meta_for("three"));
    CHECK_THROWS_WITH(depth->write(w, {values, valid, at::tensor({0.2, 1.0, 3.0}, at::kDouble)}),
                      Contains("depth: expected a range [2] (inv_min, inv_max)"));
  }
  {  // no range (a prediction, relative depth): the nominal one
    ClipWriter w(dir.path(), meta_for("relative"));
    depth->write(w, {values, valid});
    CHECK(w.meta().params.at("depth") == std::map<std::string, double>{{"inv_min", 0.1}, {"inv_max", 1.0}});
  }
  const Clip clip = write_one(dir, "depth", {values, valid, at::tensor({0.2, 3.0}, at::kDouble)}, meta_for("depth"));
  CHECK(clip.meta().params.at("depth").at("inv_min") == 0.2);
  const ClipSignal back = depth->read(clip);
  CHECK(back.range.equal(at::tensor({0.2, 3.0}, at::kDouble)));
  CHECK(back.valid.equal(valid));
  CHECK(back.values.masked_select(valid).equal(values.masked_select(valid)));
  CHECK(back.values.masked_select(valid.logical_not()).abs().max().item<float>() == 0);
}

TEST_CASE("gaze clip I/O is exact, invalid rows stay, read as 0", "[unit][clip_io]") {
  test::TempDir dir;
  at::Tensor values = at::rand({60, 2});
  at::Tensor valid = at::ones({60}, at::kBool);
  valid[10] = false;
  values[10][0] = std::nanf("");
  const Clip clip = write_one(dir, "gaze", {values, valid}, meta_for("gaze"));
  const std::string text = test::read_text(clip.file("gaze"));
  CHECK(text.rfind("t,x,y,valid\n0,", 0) == 0);
  const ClipSignal back = ModalityRegistry::global().create("gaze")->read(clip);
  CHECK(back.valid.equal(valid));
  values[10][0] = 0;
  CHECK(back.values.equal(values));
}

TEST_CASE("cam clip I/O: 9-D poses -> cam.csv [R|t] -> 9-D, row 0 identity enforced", "[unit][clip_io]") {
  test::TempDir dir;
  at::Tensor values = at::zeros({60, 9});
  for (int k = 0; k < 60; ++k) {
    const double a = 0.02 * k;
    // rotation about y by a: first two columns (cos a, 0, -sin a), (0, 1, 0)
    values[k][0] = std::cos(a);
    values[k][2] = -std::sin(a);
    values[k][4] = 1;
    values[k][6] = 0.01 * k;
    values[k][8] = -0.002 * k;
  }
  const Clip clip = write_one(dir, "cam", {values, {}}, meta_for("cam"));
  const std::string text = test::read_text(clip.file("cam"));
  INFO(text.substr(0, 200));
  CHECK(text.rfind("t,r00,r01,r02,tx,r10,r11,r12,ty,r20,r21,r22,tz\n0,1,0,0,0,0,1,0,0,0,0,1,0\n", 0) == 0);
  auto cam = ModalityRegistry::global().create("cam");
  const ClipSignal back = cam->read(clip);
  CHECK((back.values - values).abs().max().item<float>() < 1e-6);
  // A clip whose first pose is not the identity is not a standardized clip.
  test::write_text(clip.file("cam"), [&] {
    std::string t = text;
    t.replace(t.find("\n0,1,0,0,0") + 3, 1, "2");
    return t;
  }());
  CHECK_THROWS_WITH(cam->read(clip), Contains("cam.csv"));
}

TEST_CASE("load_clip_tensors reads clips on several threads in the store's order", "[unit][clip_io]") {
  test::TempDir dir;
  const int threads = at::get_num_threads();
  at::set_num_threads(3);
  auto gaze = ModalityRegistry::global().create("gaze");
  for (int i = 0; i < 12; ++i) {  // clip i: gaze at (i / 20, 1 - i / 20) throughout
    ClipMeta m = meta_for(fmt::format("c{:02d}", i));
    m.split = "train";
    const at::Tensor values = at::stack({at::full({60}, 0.05 * i), at::full({60}, 1 - 0.05 * i)}, 1);
    write_one(dir, "gaze", {values, at::ones({60}, at::kBool)}, m);
  }
  const ClipTensors all = load_clip_tensors(dir.path().string(), *gaze, {}, "train");
  REQUIRE(all.size() == 12);
  REQUIRE(all.signal.values.sizes() == at::IntArrayRef({12, 60, 2}));
  for (int i = 0; i < 12; ++i) {
    INFO(i);
    CHECK(all.ids[static_cast<size_t>(i)] == fmt::format("test/train/c{:02d}", i));
    CHECK(all.signal.values[i][59][0].item<double>() == Approx(0.05 * i));
    CHECK(all.signal.values[i][0][1].item<double>() == Approx(1 - 0.05 * i));
  }
  // max_clips keeps clips evenly spaced over the split, still in order.
  const ClipTensors some = load_clip_tensors(dir.path().string(), *gaze, {"test"}, "train", 4);
  REQUIRE(some.size() == 4);
  for (int k = 0; k < 4; ++k) {
    CHECK(some.ids[static_cast<size_t>(k)] == fmt::format("test/train/c{:02d}", 3 * k));
    CHECK(some.signal.values[k][30][0].item<double>() == Approx(0.15 * k));
  }
  CHECK_THROWS_WITH(load_clip_tensors(dir.path().string(), *gaze, {}, "val"),
                    Contains("no 'gaze' clips in split 'val'"));
  at::set_num_threads(threads);
}
