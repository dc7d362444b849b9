// dlib68's tracking mode on rendered plates (a synthetic shot of the ICT rig, head turning within ±25°):
// predicting from the previous frame's points must stay with what the predictor gives from the detector's
// box on that frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "facelab/compute.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {

// Measured with the box from the inner points (17-67): 0.8-3.0 px per frame, 1.3 px over the shot (frame 5's
// 3.0 is the detector's box changing scale). With the box from all 68 points, which grows as the jaw points
// drift outward: up to 13.1 px, 4.7 px over the shot.
TEST(Dlib68OnASyntheticShot, TrackedInnerPointsStayWithTheDetectedOnes) {
  compute::Context context;
  SynthOptions options;
  options.rig = test::ict_rig_path();
  options.out = test::scratch_dir() / "shot";
  options.frames = 24;
  options.seed = 5;
  options.yaw_range_deg = 25.0;
  const SynthResult shot = synthesise_shot(context, options);
  PlateSource source;
  source.path = shot.plates;
  Plates plates(source);

  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  LandmarkDetector detector(host, "dlib68");
  std::vector<float> previous;
  double shot_mean = 0;
  for (int frame = 1; frame <= options.frames; ++frame) {
    const std::vector<std::uint8_t> rgb = plates.frame_srgb8(frame);
    const RgbImageView image{plates.width(), plates.height(), static_cast<std::size_t>(plates.width()) * 3,
                             rgb.data()};
    const std::vector<FaceBox> boxes = detector.detect(image);
    ASSERT_FALSE(boxes.empty()) << "frame " << frame;
    const LandmarkPrediction detected = detector.predict(image, boxes.front());
    const LandmarkPrediction tracked =
        previous.empty() ? detected : detector.predict(image, boxes.front(), &previous);
    double mean = 0;
    for (int i = 17; i < 68; ++i)
      mean += std::hypot(tracked.points[2 * i] - detected.points[2 * i],
                         tracked.points[2 * i + 1] - detected.points[2 * i + 1]) / 51;
    std::printf("frame %d: tracked inner points %.2f px from the detected ones\n", frame, mean);
    EXPECT_LE(mean, 3.5) << "frame " << frame;
    shot_mean += mean / options.frames;
    previous = tracked.points;
  }
  EXPECT_LE(shot_mean, 2.0);
}

}  // namespace
}  // namespace facelab
