// A synthetic facial performance for shots with known answers (DESIGN.md §10): sparse smooth expression
// curves, blinks, speech-like jaw motion and head motion as functions of time, deterministic from a seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facelab/camera.h"

namespace facelab {

struct PerformanceOptions {
  std::uint64_t seed = 1;
  int frames = 48;
  double fps = 24.0;
  // Head rotation limits: |yaw − yaw_deg| ≤ yaw_range_deg, |pitch| ≤ pitch_range_deg etc. at every frame.
  double yaw_deg = 0.0;  // the head's mean yaw (60: a profile); the motion stays within ±yaw_range_deg of it
  double yaw_range_deg = 20.0;
  double pitch_range_deg = 8.0;
  double roll_range_deg = 4.0;
  // Head translation: within ±translation_range (rig units) per axis of `rest_translation`, the
  // camera-space t of the head at rest (the shot's framing).
  double translation_range = 1.0;
  Vec3 rest_translation{0.0, 0.0, 60.0};
  int max_active_expressions = 3;  // expression events overlapping at any time (blinks and speech aside)
};

// Bounds every curve keeps (the tests check them): weights are C¹ in time with |d²w/dt²| at most
// kMaxExpressionAcceleration (blinks: kMaxBlinkAcceleration), head angles at most kMaxHeadAcceleration times
// their range (about their centre: yaw_deg, 0 for pitch and roll).
constexpr double kMaxExpressionAcceleration = 400.0;  // s⁻²
constexpr double kMaxBlinkAcceleration = 3500.0;      // s⁻²
constexpr double kMaxHeadAcceleration = 2.5;          // s⁻² (head motion has no component above 0.25 Hz)

struct PerformanceFrame {
  double time = 0.0;            // seconds after the first frame: (frame index) / fps
  Pose pose;                    // rotation: Exp(r) = Ry(yaw)·Rx(pitch)·Rz(roll) about the camera's axes
  double yaw_deg = 0.0;         // positive turns the face toward the image's left (−x)
  double pitch_deg = 0.0;       // positive tilts it down (+y)
  double roll_deg = 0.0;        // positive turns its top toward the image's right (+x)
  std::vector<float> weights;   // one per expression name, in [0, 1]
};

struct Performance {
  std::vector<std::string> expressions;
  std::vector<PerformanceFrame> frames;
};

// The performance of a rig with `expressions` (its names, in rig order). Channels are recognised by their
// ARKit-style names where the rig has them: eyeBlink_L/R close together every 2–5 s for about 150 ms;
// jawOpen moves in syllables of 3–6 Hz within phrases; mouthClose follows jawOpen as a fraction of it
// (never exceeding it: alone it pushes the lower lip through the upper); eyeLook* stay 0 (gaze is an
// eyeball rotation no expression makes). Every other expression takes part in sparse events with smooth
// attack, hold and release, _L/_R pairs mostly together. The curves are functions of time drawn from
// `seed` alone: another fps samples the same performance, and more frames extend it.
Performance generate_performance(const std::vector<std::string>& expressions, const PerformanceOptions& options);

}  // namespace facelab
