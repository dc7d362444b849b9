// The synthetic performance generator: deterministic, bounded, sparse and smooth curves, blinks, the
// jawOpen/mouthClose rule and head rotation limits about their centre.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/error.h"
#include "facelab/performance.h"

namespace facelab {
namespace {

// ICT's expression names (ARKit-style), enough to exercise every kind of channel.
const std::vector<std::string> kExpressions = {
    "browDown_L",    "browDown_R",   "browInnerUp_L", "browInnerUp_R", "cheekPuff_L", "cheekPuff_R",
    "eyeBlink_L",    "eyeBlink_R",   "eyeLookDown_L", "eyeLookDown_R", "eyeSquint_L", "eyeSquint_R",
    "jawForward",    "jawOpen",      "mouthClose",    "mouthFunnel",   "mouthPucker", "mouthSmile_L",
    "mouthSmile_R",  "mouthFrown_L", "mouthFrown_R",  "noseSneer_L",   "noseSneer_R"};

int channel(const std::string& name) {
  return static_cast<int>(std::find(kExpressions.begin(), kExpressions.end(), name) - kExpressions.begin());
}

PerformanceOptions options(int frames, double fps, std::uint64_t seed = 7) {
  PerformanceOptions o;
  o.frames = frames;
  o.fps = fps;
  o.seed = seed;
  return o;
}

TEST(Performance, IsDeterministicForASeed) {
  const Performance a = generate_performance(kExpressions, options(200, 24));
  const Performance b = generate_performance(kExpressions, options(200, 24));
  ASSERT_EQ(a.frames.size(), 200u);
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    EXPECT_EQ(a.frames[f].weights, b.frames[f].weights) << "frame " << f;
    EXPECT_EQ(a.frames[f].pose.rotation, b.frames[f].pose.rotation) << "frame " << f;
    EXPECT_EQ(a.frames[f].pose.translation, b.frames[f].pose.translation) << "frame " << f;
  }
}

TEST(Performance, DiffersBetweenSeeds) {
  const Performance a = generate_performance(kExpressions, options(100, 24, 1));
  const Performance b = generate_performance(kExpressions, options(100, 24, 2));
  int differing = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) differing += a.frames[f].weights != b.frames[f].weights;
  EXPECT_GT(differing, 50);
}

TEST(Performance, IsAFunctionOfTimeNotOfFrameCountOrRate) {
  const Performance film = generate_performance(kExpressions, options(48, 24));
  const Performance fast = generate_performance(kExpressions, options(5 * 96, 120));
  for (int f = 0; f < 48; ++f) {
    EXPECT_EQ(film.frames[f].weights, fast.frames[5 * f].weights) << "frame " << f;
    EXPECT_EQ(film.frames[f].pose.rotation, fast.frames[5 * f].pose.rotation) << "frame " << f;
  }
}

TEST(Performance, WeightsStayInTheUnitInterval) {
  const Performance p = generate_performance(kExpressions, options(2400, 24));
  for (const PerformanceFrame& frame : p.frames)
    for (float w : frame.weights) {
      ASSERT_GE(w, 0.0f) << "at " << frame.time << " s";
      ASSERT_LE(w, 1.0f) << "at " << frame.time << " s";
    }
}

TEST(Performance, MouthCloseNeverExceedsJawOpen) {
  const Performance p = generate_performance(kExpressions, options(2400, 24));
  int closing = 0;
  for (const PerformanceFrame& frame : p.frames) {
    ASSERT_LE(frame.weights[channel("mouthClose")], frame.weights[channel("jawOpen")]) << "at " << frame.time << " s";
    closing += frame.weights[channel("mouthClose")] > 0.01f;
  }
  EXPECT_GT(closing, 0) << "mouthClose is never used";
}

TEST(Performance, BothEyesBlinkTogetherEveryFewSeconds) {
  const double fps = 120;
  const Performance p = generate_performance(kExpressions, options(60 * 120, fps));
  std::vector<double> closures;  // times the eyes pass 0.5 on closing
  for (std::size_t f = 1; f < p.frames.size(); ++f) {
    ASSERT_EQ(p.frames[f].weights[channel("eyeBlink_L")], p.frames[f].weights[channel("eyeBlink_R")]);
    if (p.frames[f - 1].weights[channel("eyeBlink_L")] < 0.5f && p.frames[f].weights[channel("eyeBlink_L")] >= 0.5f)
      closures.push_back(p.frames[f].time);
  }
  // One blink every 2–5 s over a minute.
  EXPECT_GE(closures.size(), 12u);
  EXPECT_LE(closures.size(), 30u);
  for (std::size_t i = 1; i < closures.size(); ++i) {
    EXPECT_GE(closures[i] - closures[i - 1], 1.9);
    EXPECT_LE(closures[i] - closures[i - 1], 5.1);
  }
}

TEST(Performance, BlinksLastAboutAHundredAndFiftyMilliseconds) {
  const double fps = 1000;
  const Performance p = generate_performance(kExpressions, options(20 * 1000, fps));
  int closed_frames = 0, blinks = 0;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    const bool closed = p.frames[f].weights[channel("eyeBlink_L")] > 0.0f;
    closed_frames += closed;
    blinks += closed && (f == 0 || p.frames[f - 1].weights[channel("eyeBlink_L")] == 0.0f);
  }
  ASSERT_GT(blinks, 0);
  const double mean_ms = double(closed_frames) / blinks;
  EXPECT_GE(mean_ms, 110.0);
  EXPECT_LE(mean_ms, 210.0);
}

TEST(Performance, JawMovesInSyllablesOfThreeToSixHertz) {
  const double fps = 240;
  const Performance p = generate_performance(kExpressions, options(60 * 240, fps));
  int openings = 0;
  double speaking_s = 0;
  for (std::size_t f = 1; f < p.frames.size(); ++f) {
    const float before = p.frames[f - 1].weights[channel("jawOpen")], now = p.frames[f].weights[channel("jawOpen")];
    // Each syllable opens from 0 to at least 0.048 (its smallest amplitude) and closes to 0 again.
    openings += before < 0.02f && now >= 0.02f;
    speaking_s += now > 0.0f ? 1.0 / fps : 0.0;
  }
  ASSERT_GT(speaking_s, 10.0) << "the performance hardly speaks";
  const double rate = openings / speaking_s;
  EXPECT_GE(rate, 3.0);
  EXPECT_LE(rate, 6.0);
}

TEST(Performance, OnlyAFewExpressionsAreActiveAtATime) {
  const PerformanceOptions o = options(2400, 24);
  const Performance p = generate_performance(kExpressions, o);
  const std::vector<int> special = {channel("eyeBlink_L"), channel("eyeBlink_R"), channel("jawOpen"),
                                    channel("mouthClose")};
  int most = 0, ever_active = 0;
  std::vector<bool> used(kExpressions.size(), false);
  for (const PerformanceFrame& frame : p.frames) {
    int active = 0;
    for (int c = 0; c < static_cast<int>(kExpressions.size()); ++c) {
      if (std::count(special.begin(), special.end(), c) || frame.weights[c] == 0.0f) continue;
      ++active;
      used[c] = true;
    }
    most = std::max(most, active);
  }
  for (bool u : used) ever_active += u;
  // An event moves at most an _L/_R pair.
  EXPECT_LE(most, 2 * o.max_active_expressions);
  EXPECT_GE(ever_active, 10) << "most expressions should take part over 100 s";
}

TEST(Performance, GazeChannelsStayNeutral) {
  const Performance p = generate_performance(kExpressions, options(480, 24));
  for (const PerformanceFrame& frame : p.frames) {
    EXPECT_EQ(frame.weights[channel("eyeLookDown_L")], 0.0f);
    EXPECT_EQ(frame.weights[channel("eyeLookDown_R")], 0.0f);
  }
}

TEST(Performance, WeightCurvesHaveBoundedAcceleration) {
  // Sampled finely, a smooth curve's second differences are its acceleration times dt²; per-frame noise
  // would give second differences of the order of the weights themselves.
  const double fps = 120;
  const Performance p = generate_performance(kExpressions, options(30 * 120, fps));
  for (int c = 0; c < static_cast<int>(kExpressions.size()); ++c) {
    const bool blink = kExpressions[c].rfind("eyeBlink", 0) == 0;
    const double bound = (blink ? kMaxBlinkAcceleration : kMaxExpressionAcceleration) / (fps * fps);
    double largest = 0;
    for (std::size_t f = 2; f < p.frames.size(); ++f)
      largest = std::max(largest, std::abs(double(p.frames[f].weights[c]) - 2.0 * p.frames[f - 1].weights[c] +
                                           p.frames[f - 2].weights[c]));
    EXPECT_LE(largest, bound) << kExpressions[c];
  }
}

TEST(Performance, HeadYawStaysWithinItsRange) {
  PerformanceOptions o = options(2400, 24);
  o.yaw_range_deg = 30;
  const Performance p = generate_performance(kExpressions, o);
  double widest = 0;
  for (const PerformanceFrame& frame : p.frames) {
    // Where the face looks in camera space: Exp(r)·R₀ applied to the rig's +z.
    const Mat3 r = frame.pose.matrix();
    const double forward_x = r[0][2], forward_z = r[2][2];
    const double yaw = std::atan2(-forward_x, -forward_z) * 180.0 / 3.14159265358979323846;
    EXPECT_NEAR(yaw, frame.yaw_deg, 1e-6) << "at " << frame.time << " s";
    ASSERT_LE(std::abs(yaw), o.yaw_range_deg) << "at " << frame.time << " s";
    widest = std::max(widest, std::abs(yaw));
  }
  EXPECT_GT(widest, 0.3 * o.yaw_range_deg) << "the head hardly turns";
}

TEST(Performance, HeadYawStaysWithinItsRangeOfItsCentre) {
  PerformanceOptions o = options(2400, 24);
  o.yaw_deg = 60;
  o.yaw_range_deg = 4;
  const Performance p = generate_performance(kExpressions, o);
  double sum = 0;
  for (const PerformanceFrame& frame : p.frames) {
    const Mat3 r = frame.pose.matrix();
    const double yaw = std::atan2(-r[0][2], -r[2][2]) * 180.0 / 3.14159265358979323846;
    EXPECT_NEAR(yaw, frame.yaw_deg, 1e-6) << "at " << frame.time << " s";
    ASSERT_LE(std::abs(yaw - o.yaw_deg), o.yaw_range_deg) << "at " << frame.time << " s";
    sum += yaw;
  }
  // The motion's sinusoids average out over 100 s: the mean is the centre, not one side of the range.
  EXPECT_NEAR(sum / p.frames.size(), o.yaw_deg, 0.25 * o.yaw_range_deg);
}

TEST(Performance, HeadMotionIsSmoothAndWithinItsRanges) {
  const double fps = 120;
  const PerformanceOptions o = options(60 * 120, fps);
  const Performance p = generate_performance(kExpressions, o);
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    const PerformanceFrame& frame = p.frames[f];
    ASSERT_LE(std::abs(frame.pitch_deg), o.pitch_range_deg);
    ASSERT_LE(std::abs(frame.roll_deg), o.roll_range_deg);
    for (int c = 0; c < 3; ++c)
      ASSERT_LE(std::abs(frame.pose.translation[c] - o.rest_translation[c]), o.translation_range + 1e-12);
    if (f < 2) continue;
    const PerformanceFrame &a = p.frames[f - 2], &b = p.frames[f - 1];
    const double dt2 = 1.0 / (fps * fps);
    EXPECT_LE(std::abs(frame.yaw_deg - 2 * b.yaw_deg + a.yaw_deg), kMaxHeadAcceleration * o.yaw_range_deg * dt2 * 1.01);
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(std::abs(frame.pose.rotation[c] - 2 * b.pose.rotation[c] + a.pose.rotation[c]), 2e-4);
  }
}

TEST(Performance, RejectsANonPositiveFrameRate) {
  PerformanceOptions o = options(10, 0);
  EXPECT_THROW(generate_performance(kExpressions, o), Error);
}

}  // namespace
}  // namespace facelab
