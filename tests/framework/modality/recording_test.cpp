#include <catch2/catch.hpp>

#include "framework/modality/recording.h"
#include "framework/runtime/error.h"

#include <cmath>

using namespace egom2p;
using Catch::Matchers::Contains;

TEST_CASE("value streams resample linearly over short gaps and mark the rest invalid", "[unit][recording]") {
  ValueStream s;
  s.channels = {"a", "b"};
  // a = 1 + 2 t, b = -t at t = 0, 0.1, 0.2, then a hole to 0.6; the sample at 0.7 is invalid.
  for (double t : {0.0, 0.1, 0.2, 0.6, 0.7, 0.8}) {
    s.t.push_back(t);
    s.values.push_back({1 + 2 * t, -t});
    s.valid.push_back(t != 0.7);
  }
  const ValueStream r = resample_values(s, {0.05, 0.2, 0.35, 0.63, 0.8, 0.9, -0.1}, 0.15);
  REQUIRE(r.t.size() == 7);
  CHECK(r.channels == s.channels);
  CHECK(r.valid == std::vector<bool>{true, true, false, false, true, false, false});
  CHECK(r.values[0][0] == Approx(1.1));  // between 0 and 0.1
  CHECK(r.values[0][1] == Approx(-0.05));
  CHECK(r.values[1][0] == Approx(1.4));  // on a sample: itself
  CHECK(r.values[2][0] == Approx(1.4));  // in the 0.4 s hole: the nearest sample (0.2), invalid
  CHECK(r.values[3][0] == Approx(2.2));  // next to the invalid sample: the nearest (0.6), invalid
  CHECK(r.values[4][1] == Approx(-0.8));
  CHECK(r.values[5][0] == Approx(2.6));  // past the end: the last sample, invalid
  CHECK(r.values[6][0] == Approx(1.0));  // before the start: the first
}

TEST_CASE("a recording's streams are found by name and kind", "[unit][recording]") {
  Recording rec;
  rec.path = "/data/walk0";
  PoseStream poses;
  poses.t = {0, 1};
  rec.streams["cam"] = poses;
  rec.streams["imu"] = ValueStream{};
  CHECK(rec.stream_names() == std::vector<std::string>{"cam", "imu"});
  CHECK(rec.find<PoseStream>("cam", "the cam modality")->t.size() == 2);
  CHECK(rec.find<PoseStream>("gaze", "the gaze modality") == nullptr);
  CHECK_THROWS_WITH(rec.find<FrameStream>("imu", "the imu modality"),
                    Contains("/data/walk0: stream 'imu' is a value stream, but the imu modality reads a frame stream"));
  CHECK(stream_kind(PointStream{}) == "image-point stream");
}
