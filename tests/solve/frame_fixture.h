// A frame of the ICT rig rendered by FaceLab's own image model (the plate), and a solve state near it: what the
// linearisation and optimiser tests start from. Built in the test, deterministic.
#pragma once

#include <memory>
#include <vector>

#include "facelab/compute.h"
#include "facelab/device_rig.h"
#include "facelab/linearize.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab::test {

struct FrameState {
  Pose pose;
  std::vector<double> weights;  // weight parameters (mouthClose as s)
  std::vector<double> identity;
  ShLight light{};
  KeyLight key;  // off unless a test gives the state one
};

class RenderedFrame {
 public:
  // specular: the actor's scale of the specular lobe, the plate's and the model's (0: Lambertian skin); key: a key
  // light with its cast shadows on the plate (off: none).
  explicit RenderedFrame(int width = 320, int height = 240, float specular_scale = 0.0f, const KeyLight& key = {})
      : specular(specular_scale) {
    RigLoadOptions load;
    load.identity_modes = 50;
    rig = std::make_unique<Rig>(load_rig(ict_rig_path(), load));
    camera = Intrinsics::from_fov_y(30, width, height);
    coupling = WeightCoupling::of(rig->expression_names);
    albedo = skin_albedo(*rig, 7);
    truth.pose.translation = framing_translation(*rig, camera, 0.45);
    truth.pose.rotation = yaw_pitch_roll(12, -4, 2);
    truth.weights.assign(rig->expression_count(), 0.0);
    truth.weights[rig->expression_index("jawOpen")] = 0.35;
    truth.weights[rig->expression_index("mouthClose")] = 0.4;  // s: mouthClose = 0.14
    truth.weights[rig->expression_index("browInnerUp_L")] = 0.5;
    truth.weights[rig->expression_index("eyeBlink_R")] = 0.3;
    truth.identity.assign(50, 0.0);
    for (int k = 0; k < 50; ++k) truth.identity[k] = 0.6 * std::sin(1.7 * k + 0.3);
    truth.light = key_fill_light(3);
    truth.key = key;

    RigRenderer renderer(context, *rig, 50, albedo);
    renderer.render(coefficients(truth), truth.pose, camera, truth.light, specular, truth.key);
    plate = synthetic_background(width, height);
    composite(renderer.shaded(), plate);
    device = std::make_unique<DeviceRig>(context, *rig, 50);
    device->set_albedo(albedo);
    device->set_specular(specular);
  }

  RigCoefficients coefficients(const FrameState& state) const {
    RigCoefficients c;
    const std::vector<double> w = coupling.weights(state.weights);
    c.expressions.assign(w.begin(), w.end());
    c.identity.assign(state.identity.begin(), state.identity.end());
    return c;
  }

  // The state moved off the truth by `amount` (1: about a degree, a few mm and 0.05 in the weights).
  FrameState perturbed(double amount) const {
    FrameState s = truth;
    s.pose.rotation[0] += 0.015 * amount;
    s.pose.rotation[1] -= 0.02 * amount;
    s.pose.translation[0] += 0.3 * amount;
    s.pose.translation[2] -= 0.5 * amount;
    for (std::size_t j = 0; j < s.weights.size(); ++j)
      s.weights[j] = std::clamp(s.weights[j] + 0.05 * amount * std::sin(3.1 * j + 1.0), 0.0, 1.0);
    for (std::size_t k = 0; k < s.identity.size(); ++k) s.identity[k] += 0.1 * amount * std::cos(2.3 * k);
    for (auto& row : s.light)
      for (float& v : row) v *= static_cast<float>(1.0 + 0.1 * amount);
    return s;
  }

  // Evaluates the state on the device; draws samples when asked.
  void evaluate(const FrameState& state) { device->evaluate(coefficients(state), state.pose, camera); }

  PlateWindow window(int margin = 8) const { return make_plate_window(plate, device->sample_window(camera, margin)); }

  compute::Context context;
  std::unique_ptr<Rig> rig;
  Intrinsics camera;
  WeightCoupling coupling;
  std::vector<float> albedo;
  float specular;
  FrameState truth;
  Image plate;
  std::unique_ptr<DeviceRig> device;
};

}  // namespace facelab::test
