// The optimiser on one ICT frame rendered by FaceLab's own image model (320×240, the model exact): from a state
// perturbed by about 1.4°, 6 mm and 0.05 in every weight, the photometric term with sparsity lowers the cost and
// brings the pose toward the truth, and the weights stay in their box with mouthClose ≤ jawOpen; tracking starts a
// frame from whichever of its neighbour's weights and its own init's fits the plate better; a light-only stage
// reaches the truth's light within two iterations; a stage freeing only what a known actor is given is skipped; a
// stage freeing the specular scale finds the plate's; with the policy's key light, the light stages find the
// plate's key and its shadows.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "facelab/shading.h"
#include "facelab/solve.h"
#include "frame_fixture.h"

namespace facelab {
namespace {

class SolveFrameIct : public ::testing::Test {
 protected:
  // specular: the plate's skin (the fixture's frame), 0 the Lambertian model; key: the plate's key light.
  explicit SolveFrameIct(float specular = 0.0f, const KeyLight& key = {}) : frame_(320, 240, specular, key) {}

  ActorState start(double amount) {
    const test::FrameState p = frame_.perturbed(amount);
    ActorState state;
    ActorFrame f;
    f.frame = 1;
    f.status = FrameStatus::kOk;
    f.pose = p.pose;
    f.weights = frame_.coupling.weights(p.weights);
    f.light = frame_.truth.light;
    state.frames.push_back(f);
    state.identity = frame_.truth.identity;
    state.albedo = frame_.albedo;
    state.light = frame_.truth.light;
    state.specular = frame_.specular;
    state.keyframes = {0};
    return state;
  }

  ActorInputs inputs() {
    ActorInputs in;
    in.rig = frame_.rig.get();
    in.camera = frame_.camera;
    in.plate = [this](int) -> const Image& { return frame_.plate; };
    in.solve_identity = false;
    return in;
  }

  static SolvePolicy photometric_only() {
    SolvePolicy policy = SolvePolicy::defaults();
    policy.terms = json::Value::parse(R"({"photometric": {"robust": {"kind": "huber", "scale": 0.05}},
                                           "sparsity": {"weight": 0.002}})");
    policy.tracking.iterations = 10;
    policy.tracking.levels = {2, 1, 0};
    return policy;
  }

  double weight_error(const ActorState& s) const {
    const std::vector<double> truth = frame_.coupling.weights(frame_.truth.weights);
    double sum = 0;
    for (std::size_t j = 0; j < truth.size(); ++j) sum += std::fabs(s.frames[0].weights[j] - truth[j]);
    return sum / truth.size();
  }

  // Two frames of the same plate, with no iterations anywhere: what tracking leaves in the second frame is the
  // start it chose, from the first frame's weights (`neighbour`) or its own init's (`own`).
  std::vector<double> tracked_start(const std::vector<double>& neighbour, const std::vector<double>& own,
                                    SolvePolicy policy = photometric_only()) {
    policy.stages.resize(1);
    policy.stages[0].iterations = 0;
    policy.tracking.iterations = 0;
    policy.window = 0;
    ActorSolver solver(frame_.context, host_, policy, inputs());
    ActorState state = start(0.0);
    state.frames.push_back(state.frames[0]);
    state.frames[1].frame = 2;
    state.frames[0].weights = neighbour;
    state.frames[1].weights = own;
    solver.run(state);
    return state.frames[1].weights;
  }

  // The truth with both eyes shut: a blink the neighbour still holds.
  std::vector<double> shut() const {
    std::vector<double> w = frame_.coupling.weights(frame_.truth.weights);
    w[frame_.rig->expression_index("eyeBlink_L")] = w[frame_.rig->expression_index("eyeBlink_R")] = 1.0;
    return w;
  }

  test::RenderedFrame frame_;
  PluginHost host_{{FACELAB_TEST_PLUGIN_DIR}};
};

TEST_F(SolveFrameIct, PhotometricAndSparsityBringAPerturbedFrameTowardTheTruth) {
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(1.0);
  const double rotation_before = rotation_difference_deg(state.frames[0].pose, frame_.truth.pose);
  const double weights_before = weight_error(state);
  const StageReport r = solver.track(state, 0);
  const double rotation = rotation_difference_deg(state.frames[0].pose, frame_.truth.pose);
  double translation = 0;
  for (int k = 0; k < 3; ++k)
    translation = std::max(translation, std::fabs(state.frames[0].pose.translation[k] - frame_.truth.pose.translation[k]));
  std::printf("cost at %s in %d iterations; rotation %.3f -> %.3f deg, translation %.3f cm, weight MAE %.4f -> %.4f\n",
              r.level_costs().c_str(), r.iterations, rotation_before, rotation, translation, weights_before,
              weight_error(state));
  // Measured (PoCL, 2 cores): cost at level 2: 0.120 -> 0.0135, level 1: 0.0133 -> 0.0110, level 0: 0.0145 ->
  // 0.0088 in 30 iterations, rotation 1.43 -> 0.13 deg, translation 0.013 cm, weight MAE 0.013 -> 0.014 (sparsity
  // 0.002 on a single frame: the weights that barely change the image drift). Every level lowers its own cost
  // (costs do not compare across levels); the bounds are 1.5x the coarsest level's ratio (0.113) and the finest's
  // (0.61), and 1.5x what the code achieved when they were set for the others (0.22 deg, 0.14 cm, 0.018).
  ASSERT_EQ(r.levels.size(), 3u);
  for (const LevelCost& l : r.levels) EXPECT_LT(l.after, l.before) << "level " << l.level;
  EXPECT_LT(r.levels.front().after, 0.17 * r.levels.front().before);
  EXPECT_LT(r.levels.back().after, 0.91 * r.levels.back().before);
  EXPECT_LT(rotation, 0.33);
  EXPECT_LT(translation, 0.2);
  EXPECT_LT(weight_error(state), 0.027);
  const ActorFrame& f = state.frames[0];
  for (double w : f.weights) {
    EXPECT_GE(w, 0.0);
    EXPECT_LE(w, 1.0);
  }
  EXPECT_LE(f.weights[frame_.rig->expression_index("mouthClose")], f.weights[frame_.rig->expression_index("jawOpen")]);
}

TEST_F(SolveFrameIct, NanPlatePixelsAreLeftOutAndDoNotPoisonTheSolve) {
  // A 24×24 hole of NaN over the face (a broken pixel region of a plate).
  const int cx = frame_.camera.width / 2, cy = frame_.camera.height / 2;
  for (int y = cy - 12; y < cy + 12; ++y)
    for (int x = cx - 12; x < cx + 12; ++x)
      for (int c = 0; c < 3; ++c) frame_.plate.pixel(x, y)[c] = std::numeric_limits<float>::quiet_NaN();
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(1.0);
  const StageReport r = solver.track(state, 0);
  const double rotation = rotation_difference_deg(state.frames[0].pose, frame_.truth.pose);
  std::printf("with a NaN hole: cost at %s, rotation %.3f deg\n", r.level_costs().c_str(), rotation);
  // Measured: cost at level 2: 0.104 -> 0.0132, level 1: 0.0138 -> 0.0101, level 0: 0.0126 -> 0.0097, rotation
  // 0.26 deg. The coarsest level's bound is 1.5x its ratio (0.128).
  ASSERT_EQ(r.levels.size(), 3u);
  for (const LevelCost& l : r.levels) {
    EXPECT_TRUE(std::isfinite(l.after)) << "level " << l.level;
    EXPECT_LT(l.after, l.before) << "level " << l.level;
  }
  EXPECT_LT(r.levels.front().after, 0.19 * r.levels.front().before);
  EXPECT_LT(rotation, 0.5);
}

TEST_F(SolveFrameIct, AFrameWithoutAFaceKeepsItsStatusAndTheOthersAreSolved) {
  SolvePolicy policy = photometric_only();
  policy.stages.resize(1);  // light only on the keyframe: this test is about the frame statuses
  policy.window = 0;
  ActorSolver solver(frame_.context, host_, policy, inputs());
  ActorState state = start(0.5);
  ActorFrame empty;
  empty.frame = 2;
  empty.status = FrameStatus::kNoFace;
  empty.weights.assign(frame_.rig->expression_count(), 0.0);
  state.frames.push_back(empty);
  state.frames.push_back(state.frames[0]);
  state.frames[2].frame = 3;
  state.keyframes.clear();
  solver.run(state);
  EXPECT_EQ(state.frames[1].status, FrameStatus::kNoFace);
  EXPECT_FALSE(state.frames[1].tracked);
  EXPECT_EQ(state.frames[0].status, FrameStatus::kOk);
  EXPECT_EQ(state.frames[2].status, FrameStatus::kOk);
  EXPECT_TRUE(state.frames[0].tracked && state.frames[2].tracked);
  EXPECT_GT(state.frames[2].photometric_rms, 0.0);
}

TEST_F(SolveFrameIct, TrackingStartsFromTheFramesOwnInitWhenItFitsBetterThanTheNeighbours) {
  const std::vector<double> truth = frame_.coupling.weights(frame_.truth.weights);
  EXPECT_EQ(tracked_start(shut(), truth), truth);
}

TEST_F(SolveFrameIct, TrackingStartsFromTheNeighbourWhenItsOwnInitFitsWorse) {
  const std::vector<double> truth = frame_.coupling.weights(frame_.truth.weights);
  EXPECT_EQ(tracked_start(truth, shut()), truth);
}

TEST_F(SolveFrameIct, TrackingStartIsJudgedByTheImageNotByTheSparsityPrior) {
  // A prior strong enough that the neighbour's neutral face has the lower total cost: the start is still the
  // frame's own, true weights, which fit the plate.
  SolvePolicy policy = photometric_only();
  policy.terms["sparsity"]["weight"] = 10.0;
  const std::vector<double> truth = frame_.coupling.weights(frame_.truth.weights);
  const std::vector<double> neutral(truth.size(), 0.0);
  EXPECT_EQ(tracked_start(neutral, truth, policy), truth);
}

TEST_F(SolveFrameIct, AStageFreeingOnlyWhatAKnownActorIsGivenIsSkipped) {
  SolvePolicy policy = photometric_only();
  SolveStage stage;
  stage.name = "albedo+identity";
  stage.blocks.albedo = stage.blocks.identity = true;
  stage.iterations = 3;
  stage.levels = {0};
  ActorInputs in = inputs();
  in.solve_albedo = false;
  ActorSolver solver(frame_.context, host_, policy, in);
  ActorState state = start(0.5);
  const ActorState before = state;
  const StageReport report = solver.solve_keyframes(state, stage);
  EXPECT_EQ(report.iterations, 0);
  EXPECT_EQ(state.frames[0].pose.translation, before.frames[0].pose.translation);
  EXPECT_EQ(state.frames[0].weights, before.frames[0].weights);
  EXPECT_EQ(state.albedo, before.albedo);
}

TEST_F(SolveFrameIct, ACoarseLevelHoldsTheTruthWhereTheFaceSeesItAndTheBoxPyramidMovesIt) {
  // From the truth, pose-only iterations at level 1: the box pyramid blends the background into the face's
  // silhouette pixels, which the point-sampled model reads as a face too large; the face's own view of the
  // level does not.
  auto drift_mm = [&](int face_levels_max_pixels) {
    SolvePolicy policy = photometric_only();
    policy.face_levels_max_pixels = face_levels_max_pixels;
    SolveStage stage;
    stage.name = "pose";
    stage.blocks.pose = true;
    stage.iterations = 4;
    stage.levels = {1};
    ActorSolver solver(frame_.context, host_, policy, inputs());
    ActorState state = start(0.0);
    solver.solve_keyframes(state, stage);
    double d = 0;
    for (int k = 0; k < 3; ++k) d += std::pow(state.frames[0].pose.translation[k] - frame_.truth.pose.translation[k], 2);
    return 10 * std::sqrt(d);  // ICT's units are cm
  };
  const double face = drift_mm(SolvePolicy::defaults().face_levels_max_pixels), box = drift_mm(0);
  std::printf("level-1 pose iterations from the truth: %.2f mm with the face's view, %.2f mm with the box pyramid\n",
              face, box);
  EXPECT_LT(face, box / 3);
}

TEST_F(SolveFrameIct, ALightOnlyStageReachesTheTruthsLightInTwoIterations) {
  // The light is linear in the residual: Gauss-Newton solves it in one step, and the damping must not hold it
  // back (an LM that starts at μ = 1 is still 20% off after two).
  SolvePolicy policy = photometric_only();
  policy.stages.resize(1);
  policy.stages[0].iterations = 2;
  policy.stages[0].levels = {0};
  ActorSolver solver(frame_.context, host_, policy, inputs());
  ActorState state = start(0.0);
  state.light = constant_light(1.0f, 1.0f, 1.0f);
  solver.solve_keyframes(state, policy.stages[0]);
  double error = 0, norm = 0;
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) {
      error += std::pow(state.light[k][c] - frame_.truth.light[k][c], 2);
      norm += std::pow(frame_.truth.light[k][c], 2);
    }
  std::printf("light after two iterations: relative error %.3g\n", std::sqrt(error / norm));
  EXPECT_LT(std::sqrt(error / norm), 0.01);
}

// The plate's skin is oilier than the shot says: a lobe of scale 1.6 against the start's 1.
class SolveSpecularIct : public SolveFrameIct {
 protected:
  SolveSpecularIct() : SolveFrameIct(1.6f) {}
};

TEST_F(SolveSpecularIct, AStageFreeingTheSpecularScaleFindsThePlates) {
  SolveStage stage;
  stage.name = "light+pose+specular";
  stage.blocks.light = stage.blocks.pose = stage.blocks.specular = true;
  stage.iterations = 6;
  stage.levels = {1, 0};
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(0.5);
  state.specular = 1.0;
  const StageReport report = solver.solve_keyframes(state, stage);
  std::printf("specular 1 -> %.4f (the plate's 1.6) in %d iterations, cost at %s\n", state.specular,
              report.iterations, report.level_costs().c_str());
  EXPECT_NEAR(state.specular, 1.6, 0.08);
}

TEST_F(SolveSpecularIct, ThePhotometricRmsShadesWithTheStatesScale) {
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(0.0);
  const double at_the_plates = solver.photometric_rms(state, 0);
  state.specular = 0.0;
  const double lambertian = solver.photometric_rms(state, 0);
  std::printf("photometric RMS at the truth: %.5f with the plate's scale, %.5f without the lobe\n", at_the_plates,
              lambertian);
  EXPECT_LT(at_the_plates, 0.5 * lambertian);
}

TEST_F(SolveSpecularIct, AStageThatDoesNotFreeItKeepsTheShotsScale) {
  SolveStage stage;
  stage.name = "light+pose";
  stage.blocks.light = stage.blocks.pose = true;
  stage.iterations = 3;
  stage.levels = {0};
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(0.5);
  state.specular = 1.0;
  solver.solve_keyframes(state, stage);
  EXPECT_EQ(state.specular, 1.0);
}

// The plate has a key light from the upper right with its cast shadows (the nose's on the far cheek, the chin's on
// the neck) beside the SH light.
KeyLight plate_key() {
  KeyLight key;
  key.direction = normalised_direction({0.6f, -0.5f, -0.6f}, "the plate's key");
  key.radiance = {0.6f, 0.55f, 0.5f};
  return key;
}

class SolveKeyIct : public SolveFrameIct {
 protected:
  SolveKeyIct() : SolveFrameIct(0.0f, plate_key()) {}

  static SolvePolicy with_key() {
    SolvePolicy policy = photometric_only();
    policy.key_light = true;
    return policy;
  }

  static SolveStage light_and_pose() {
    SolveStage stage;
    stage.name = "light+pose";
    stage.blocks.light = stage.blocks.pose = true;
    stage.iterations = 6;
    stage.levels = {1, 0};
    return stage;
  }

  static double degrees_between(const std::array<float, 3>& a, const std::array<float, 3>& b) {
    const double c = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2];
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
  }
};

TEST_F(SolveKeyIct, TheLightStagesFindThePlatesKeyLight) {
  ActorSolver solver(frame_.context, host_, with_key(), inputs());
  ActorState state = start(0.5);
  const StageReport report = solver.solve_keyframes(state, light_and_pose());
  const KeyLight truth = plate_key();
  const double angle = degrees_between(state.key.direction, truth.direction);
  std::printf("key toward (%.3f, %.3f, %.3f), %.2f° from the plate's; radiance (%.3f, %.3f, %.3f) for (%.2f, %.2f, "
              "%.2f); cost at %s\n", state.key.direction[0], state.key.direction[1], state.key.direction[2], angle,
              state.key.radiance[0], state.key.radiance[1], state.key.radiance[2], truth.radiance[0],
              truth.radiance[1], truth.radiance[2], report.level_costs().c_str());
  // Measured 5.3° and 19% low. The shadows' edges have no derivative (the visibility is frozen per linearisation),
  // so the direction is the best of the candidates refined through the lit cosine alone, and the SH light takes
  // up part of the unshadowed key.
  EXPECT_LT(angle, 8.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(state.key.radiance[c], truth.radiance[c], 0.25 * truth.radiance[c]);
}

TEST_F(SolveKeyIct, ThePlatesKeyFitsItBetterThanTheShLightAlone) {
  // At the truth's geometry: the SH light alone, solved, leaves the shadows; with the truth's key it is exact.
  SolvePolicy policy = with_key();
  ActorSolver solver(frame_.context, host_, policy, inputs());
  ActorState state = start(0.0);
  state.key = state.frames[0].key = plate_key();
  const double with_its_key = solver.photometric_rms(state, 0);
  SolvePolicy without = photometric_only();
  without.stages.resize(1);
  without.stages[0].iterations = 3;
  without.stages[0].levels = {0};
  ActorSolver sh_only(frame_.context, host_, without, inputs());
  ActorState lit = start(0.0);
  sh_only.solve_keyframes(lit, without.stages[0]);
  lit.frames[0].light = lit.light;  // the keyframe stages solve the shared light; the RMS reads the frame's
  const double sh_light = sh_only.photometric_rms(lit, 0);
  std::printf("photometric RMS at the truth: %.5f with the plate's key, %.5f with the SH light solved alone\n",
              with_its_key, sh_light);
  EXPECT_LT(with_its_key, 0.3 * sh_light);
}

TEST_F(SolveKeyIct, WithoutThePolicysKeyLightTheStateHasNone) {
  ActorSolver solver(frame_.context, host_, photometric_only(), inputs());
  ActorState state = start(0.5);
  solver.solve_keyframes(state, light_and_pose());
  EXPECT_FALSE(state.key.on());
}

}  // namespace
}  // namespace facelab
