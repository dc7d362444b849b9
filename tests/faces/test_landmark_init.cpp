// Landmark init on the ICT rig from landmarks whose answer is known: projections of the iBUG-68 vertices of
// a random actor (identity, sparse expression, pose) made here, with 0.3 px of noise.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "facelab/error.h"
#include "facelab/landmark_embedding.h"
#include "facelab/landmark_init.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNoisePx = 0.3;

const Rig& rig() {
  static const Rig r = [] {
    RigLoadOptions options;
    options.identity_modes = 50;
    return load_rig(test::ict_rig_path(), options);
  }();
  return r;
}

Intrinsics camera() { return Intrinsics::from_fov_y(30, 640, 480); }

struct Truth {
  Pose pose;
  std::vector<double> weights;
};

// A sparse expression (four shapes, mouthClose never above jawOpen) at yaw `yaw_deg`, pitch 5°, framed as
// synthetic shots frame the neutral.
Truth random_truth(std::mt19937& random, double yaw_deg) {
  Truth truth;
  truth.weights.assign(rig().expression_count(), 0.0);
  std::uniform_int_distribution<int> shape(0, rig().expression_count() - 1);
  std::uniform_real_distribution<double> amount(0.1, 0.6);
  for (int i = 0; i < 4; ++i) truth.weights[shape(random)] = amount(random);
  const int close = rig().expression_index("mouthClose"), open = rig().expression_index("jawOpen");
  truth.weights[close] = std::min(truth.weights[close], truth.weights[open]);
  truth.pose.rotation = {5 * kPi / 180, yaw_deg * kPi / 180, 0};
  truth.pose.translation = framing_translation(rig(), camera(), 0.35);
  return truth;
}

std::vector<double> random_identity(std::mt19937& random) {
  std::normal_distribution<double> normal(0, rig().identity_weight_stddev);
  std::vector<double> identity(50);
  for (double& a : identity) a = normal(random);
  return identity;
}

LandmarkObservation observe(const Truth& truth, const std::vector<double>& identity, int frame,
                            std::mt19937& random) {
  RigCoefficients coefficients;
  coefficients.expressions.assign(truth.weights.begin(), truth.weights.end());
  coefficients.identity.assign(identity.begin(), identity.end());
  const RigEvaluation gt =
      evaluate_rig_twin(rig(), 50, coefficients, truth.pose, camera(), rig().landmarks.at("ibug68"));
  std::normal_distribution<float> noise(0, kNoisePx);
  LandmarkObservation observation;
  observation.frame = frame;
  for (float p : gt.pixels) observation.points.push_back(p + noise(random));
  observation.confidence.assign(68, 1.0f);
  return observation;
}

double translation_error(const Pose& a, const Pose& b) {
  return std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1],
                    a.translation[2] - b.translation[2]);
}

LandmarkInitializer initializer(LandmarkInitOptions options = {}) {
  return LandmarkInitializer(rig(), camera(), LandmarkCorrespondence::from_vertex_set(rig(), "ibug68"), options);
}

// The landmarks' centre in camera space and their RMS distance from it, at the neutral expression: what
// a landmark solve sees of the actor's position and size.
struct FaceExtent {
  Vec3 centre{0, 0, 0};
  double size = 0;
};

FaceExtent face_extent(const Pose& pose, const std::vector<double>& identity) {
  RigCoefficients coefficients;
  coefficients.identity.assign(identity.begin(), identity.end());
  const RigEvaluation eval = evaluate_rig_twin(rig(), 50, coefficients, pose, camera(), rig().landmarks.at("ibug68"));
  FaceExtent extent;
  const std::size_t n = eval.camera_positions.size() / 3;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) extent.centre[c] += eval.camera_positions[3 * i + c] / n;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) extent.size += std::pow(eval.camera_positions[3 * i + c] - extent.centre[c], 2) / n;
  extent.size = std::sqrt(extent.size);
  return extent;
}

enum class Actor { kKnown, kUnknown };

// The largest errors over a case's frames as measured with these seeds and 0.3 px of noise (Release build,
// AMD EPYC). The targets (3°, 1 cm, 1.5 px) sit far above what landmarks whose
// answer is exact give, so the tests hold the code to what it achieves, with kMargin for another compiler
// or Ceres version: a regression to 3× the figure fails.
struct Measured {
  double rotation_deg, position_cm, reprojection_px;
};
constexpr double kMargin = 1.5;

// Three frames of one actor around `yaw_deg`, solved without a given pose. A known actor's identity is
// given; an unknown one's is solved, and then its size and distance trade off exactly (a face s times
// larger at s times the distance projects the same), so its position is compared after scaling by the
// size ratio, and the raw depth error only printed: the identity prior alone pins the size.
void expect_recovered(double yaw_deg, Actor actor, const Measured& measured) {
  std::mt19937 random(static_cast<unsigned>(7 + yaw_deg));
  const std::vector<double> identity = random_identity(random);
  std::vector<Truth> truths;
  std::vector<LandmarkObservation> frames;
  for (int f = 0; f < 3; ++f) {
    truths.push_back(random_truth(random, yaw_deg + 5.0 * (f - 1)));
    frames.push_back(observe(truths.back(), identity, f + 1, random));
  }
  LandmarkInitOptions options;
  options.solve_identity = actor == Actor::kUnknown;
  options.landmark_sigma_px = kNoisePx;  // the MAP weighting for the noise these landmarks have
  LandmarkInitializer init = initializer(options);
  if (actor == Actor::kKnown) init.set_identity(identity);
  const LandmarkInitResult result = init.run(frames);
  ASSERT_EQ(result.frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    const LandmarkFrameInit& solved = result.frames[f];
    ASSERT_EQ(solved.status, FrameStatus::kOk) << "frame " << f + 1;
    const double rotation = rotation_difference_deg(solved.pose, truths[f].pose);
    const FaceExtent truth = face_extent(truths[f].pose, identity);
    const FaceExtent estimate = face_extent(solved.pose, result.identity);
    const double scale = truth.size / estimate.size;
    double position = 0;
    for (int c = 0; c < 3; ++c) position += std::pow(estimate.centre[c] * scale - truth.centre[c], 2);
    position = std::sqrt(position);
    const double translation = translation_error(solved.pose, truths[f].pose);
    std::cout << "yaw " << yaw_deg << " frame " << f + 1 << ": rotation error " << rotation << " deg, translation "
              << translation << " cm (depth " << solved.pose.translation[2] - truths[f].pose.translation[2]
              << " at " << truths[f].pose.translation[2] << "), size ratio " << 1 / scale
              << ", face centre after scaling " << position << " cm, reprojection " << solved.reprojection_error_px
              << " px over " << solved.landmarks_used << " landmarks\n";
    EXPECT_LE(rotation, kMargin * measured.rotation_deg) << "frame " << f + 1;
    EXPECT_LE(actor == Actor::kKnown ? translation : position, kMargin * measured.position_cm) << "frame " << f + 1;
    EXPECT_LE(solved.reprojection_error_px, kMargin * measured.reprojection_px) << "frame " << f + 1;
  }
}

TEST(LandmarkInit, RecoversAKnownActorsPoseFromAFrontalStartWithoutAGivenPose) {
  expect_recovered(0, Actor::kKnown, {0.251, 0.080, 0.395});
}

TEST(LandmarkInit, RecoversAKnownActorsPoseFromASixtyDegreeProfileStartWithoutAGivenPose) {
  expect_recovered(60, Actor::kKnown, {0.431, 0.341, 0.425});
}

TEST(LandmarkInit, RecoversAnUnknownActorsPoseUpToItsSizeFromAFrontalStart) {
  expect_recovered(0, Actor::kUnknown, {0.261, 0.088, 0.400});
}

TEST(LandmarkInit, RecoversAnUnknownActorsPoseUpToItsSizeFromASixtyDegreeProfileStart) {
  expect_recovered(60, Actor::kUnknown, {0.512, 0.275, 0.373});
}

TEST(LandmarkInit, FirstGuessFromTheRigidPointsIsNearTheTruth) {
  std::mt19937 random(3);
  const Truth truth = random_truth(random, 60);
  const LandmarkFrameInit guess = initializer().first_guess(observe(truth, random_identity(random), 1, random));
  ASSERT_EQ(guess.status, FrameStatus::kOk);
  std::cout << "PnP on the neutral: rotation error " << rotation_difference_deg(guess.pose, truth.pose)
            << " deg, translation " << translation_error(guess.pose, truth.pose) << " cm\n";
  // The neutral is not the actor and the expression is unknown, yet its rigid points place the head this
  // near (measured: 1.02°, 0.95 cm).
  EXPECT_LE(rotation_difference_deg(guess.pose, truth.pose), kMargin * 1.02);
  EXPECT_LE(translation_error(guess.pose, truth.pose), kMargin * 0.95);
}

TEST(LandmarkInit, ExcludesTheLandmarksHiddenOnAProfile) {
  std::mt19937 random(11);
  const std::vector<double> identity = random_identity(random);
  const Truth truth = random_truth(random, 60);
  LandmarkInitOptions options;
  options.solve_identity = false;
  LandmarkInitializer init = initializer(options);
  init.set_identity(identity);
  // The observations keep the hidden points where they project (as a detector guesses them), confident.
  const LandmarkFrameInit solved = init.solve_keyframes({observe(truth, identity, 1, random)})[0];
  ASSERT_EQ(solved.status, FrameStatus::kOk);

  const std::vector<std::uint8_t> seen = init.visible(truth.pose, truth.weights);
  int hidden = 0, disagree = 0, hidden_jaw_used = 0;
  for (int point = 0; point < 68; ++point) {
    const bool used = std::count(solved.used.begin(), solved.used.end(), point) > 0;
    hidden += !seen[point];
    hidden_jaw_used += point <= 16 && used && !seen[point];
    if (used != static_cast<bool>(seen[point])) {
      ++disagree;
      std::cout << "point " << point << (used ? " used, hidden at the truth\n" : " unused, visible at the truth\n");
    }
  }
  std::cout << "60 deg profile: " << hidden << " of 68 landmarks hidden at the truth, " << solved.landmarks_used
            << " used, " << disagree << " disagreeing\n";
  EXPECT_GE(hidden, 8);  // the far jaw at least
  EXPECT_EQ(hidden_jaw_used, 0);
  // The estimate is not exactly the truth: points grazing the silhouette (brow, nose, lid, lip) may go
  // either way.
  EXPECT_LE(disagree, 3);
  EXPECT_NEAR(solved.landmarks_used, 68 - hidden, 2);
}

TEST(LandmarkInit, FrameWithoutLandmarksIsNoFaceAndTheOthersStillSolve) {
  std::mt19937 random(5);
  const std::vector<double> identity = random_identity(random);
  std::vector<Truth> truths = {random_truth(random, 10), random_truth(random, 12), random_truth(random, 14)};
  std::vector<LandmarkObservation> frames;
  for (int f = 0; f < 3; ++f) frames.push_back(observe(truths[f], identity, f + 1, random));
  frames[1].points.clear();
  frames[1].confidence.clear();
  const LandmarkInitResult result = initializer().run(frames);
  EXPECT_EQ(result.frames[1].status, FrameStatus::kNoFace);
  for (int f : {0, 2}) {
    ASSERT_EQ(result.frames[f].status, FrameStatus::kOk);
    const double rotation = rotation_difference_deg(result.frames[f].pose, truths[f].pose);
    std::cout << "frame " << f + 1 << " beside the empty frame: rotation error " << rotation << " deg\n";
    EXPECT_LE(rotation, kMargin * 1.82);  // measured: 1.55°, 1.81° (an unknown actor, no noise model)
  }
}

TEST(LandmarkInit, ProgressCountsTheKeyframesThenEveryOtherFrame) {
  std::mt19937 random(6);
  const std::vector<double> identity = random_identity(random);
  std::vector<LandmarkObservation> frames;
  for (int f = 0; f < 6; ++f) frames.push_back(observe(random_truth(random, 2.0 * f), identity, f + 1, random));
  frames[3] = LandmarkObservation{4, {}, {}};
  LandmarkInitOptions options;
  options.max_keyframes = 2;
  std::vector<std::pair<int, int>> calls;
  initializer(options).run(frames, [&](int done, int total) { calls.emplace_back(done, total); });
  const std::vector<std::pair<int, int>> expected = {{2, 6}, {3, 6}, {4, 6}, {5, 6}, {6, 6}};
  EXPECT_EQ(calls, expected);
}

TEST(LandmarkInit, TooFewConfidentPointsFailWithAReason) {
  std::mt19937 random(8);
  LandmarkObservation frame = observe(random_truth(random, 0), random_identity(random), 3, random);
  std::fill(frame.confidence.begin() + 5, frame.confidence.end(), 0.0f);
  const LandmarkFrameInit result = initializer().first_guess(frame);
  EXPECT_EQ(result.status, FrameStatus::kFailed);
  EXPECT_NE(result.reason.find("only 5 landmarks"), std::string::npos) << result.reason;
}

TEST(LandmarkInit, PointsWithoutConfidenceAreNotUsed) {
  std::mt19937 random(9);
  LandmarkObservation frame = observe(random_truth(random, 0), random_identity(random), 1, random);
  for (int point = 48; point < 68; ++point) frame.confidence[point] = 0.1f;  // the mouth
  const LandmarkFrameInit solved = initializer().solve_keyframes({frame})[0];
  ASSERT_EQ(solved.status, FrameStatus::kOk);
  EXPECT_TRUE(std::all_of(solved.used.begin(), solved.used.end(), [](int p) { return p < 48; }));
  EXPECT_GE(solved.landmarks_used, 40);  // the rest of the face, but for a few the lids and nose hide
}

TEST(LandmarkInit, WrongPointCountIsAUsageErrorNamingTheFrame) {
  LandmarkObservation frame;
  frame.frame = 17;
  frame.points.assign(2 * 67, 100.0f);
  frame.confidence.assign(67, 1.0f);
  const Error error = test::capture_error([&] { initializer().run({frame}); });
  EXPECT_EQ(error.kind(), ErrorKind::kUsage);
  EXPECT_EQ(error.frame_number(), 17);
}

// What a silhouette-following detector (dlib) reports: the iBUG-68 vertices, but the jaw points 0–16 on the
// outline, where the contour rule of landmark_embedding.h puts them for the true pose, with the noise.
LandmarkObservation observe_jaw_on_outline(const Truth& truth, const std::vector<double>& identity, int frame,
                                           std::mt19937& random) {
  LandmarkObservation observation = observe(truth, identity, frame, random);
  RigCoefficients coefficients;
  coefficients.expressions.assign(truth.weights.begin(), truth.weights.end());
  coefficients.identity.assign(identity.begin(), identity.end());
  const RigEvaluation gt = evaluate_rig_twin(rig(), 50, coefficients, truth.pose, camera());
  std::normal_distribution<float> noise(0, kNoisePx);
  for (int k = 0; k <= 16; ++k) {
    EmbeddedPoint point;
    point.kind = EmbeddedPoint::Kind::kContour;
    point.contour = "jaw";
    point.index = k;
    const int v = contour_vertex(rig(), point, gt.rig_positions, truth.pose);
    for (int c = 0; c < 2; ++c) observation.points[2 * k + c] = gt.pixels[2 * v + c] + noise(random);
  }
  return observation;
}

void expect_jaw_on_outline_recovered(double yaw_deg, const Measured& measured) {
  std::mt19937 random(static_cast<unsigned>(17 + yaw_deg));
  const std::vector<double> identity = random_identity(random);
  const Truth truth = random_truth(random, yaw_deg);
  LandmarkInitOptions options;
  options.solve_identity = false;
  options.landmark_sigma_px = kNoisePx;
  LandmarkInitializer init(rig(), camera(), LandmarkCorrespondence::from_vertex_set(rig(), "ibug68", "jaw"), options);
  init.set_identity(identity);
  const LandmarkFrameInit solved = init.solve_keyframes({observe_jaw_on_outline(truth, identity, 1, random)})[0];
  ASSERT_EQ(solved.status, FrameStatus::kOk);
  const auto jaw_used = std::count_if(solved.used.begin(), solved.used.end(), [](int p) { return p <= 16; });
  std::cout << "yaw " << yaw_deg << ": rotation error " << rotation_difference_deg(solved.pose, truth.pose)
            << " deg, translation " << translation_error(solved.pose, truth.pose) << " cm, reprojection "
            << solved.reprojection_error_px << " px, " << jaw_used << " of 17 jaw points used\n";
  EXPECT_LE(rotation_difference_deg(solved.pose, truth.pose), kMargin * measured.rotation_deg);
  EXPECT_LE(translation_error(solved.pose, truth.pose), kMargin * measured.position_cm);
  EXPECT_LE(solved.reprojection_error_px, kMargin * measured.reprojection_px);
  EXPECT_EQ(jaw_used, 17);  // the outline is always in sight
}

TEST(LandmarkInit, JawPointsOnTheOutlineFollowTheContourRuleFromAFrontalStart) {
  expect_jaw_on_outline_recovered(0, {0.323, 0.181, 0.486});
}

TEST(LandmarkInit, JawPointsOnTheOutlineFollowTheContourRuleFromASixtyDegreeProfileStart) {
  expect_jaw_on_outline_recovered(60, {0.293, 0.060, 0.482});
}

// The same outline with the jaw fixed to its landmark vertices: on a profile the far side's vertices are
// hidden behind the face, so the points that hold the jawline are dropped.
TEST(LandmarkInit, JawPointsOnTheOutlineAreLostOnAProfileAsFixedVertices) {
  std::mt19937 random(77);
  const std::vector<double> identity = random_identity(random);
  const Truth truth = random_truth(random, 60);
  const LandmarkObservation observation = observe_jaw_on_outline(truth, identity, 1, random);
  LandmarkInitOptions options;
  options.solve_identity = false;
  options.landmark_sigma_px = kNoisePx;
  long jaw_used[2];
  for (int contour = 0; contour < 2; ++contour) {
    LandmarkInitializer init(rig(), camera(),
                             LandmarkCorrespondence::from_vertex_set(rig(), "ibug68", contour ? "jaw" : ""), options);
    init.set_identity(identity);
    const std::vector<int> used = init.solve_keyframes({observation})[0].used;
    jaw_used[contour] = std::count_if(used.begin(), used.end(), [](int p) { return p <= 16; });
  }
  std::cout << "jaw points used on a 60 deg profile: " << jaw_used[0] << " as fixed vertices, " << jaw_used[1]
            << " as contour slots\n";
  EXPECT_LE(jaw_used[0], 12);
  EXPECT_EQ(jaw_used[1], 17);
}

TEST(LandmarkInit, JawContourTheRigLacksIsAValidationErrorNamingTheKey) {
  const Error error = test::capture_error([] { LandmarkCorrespondence::from_vertex_set(rig(), "ibug68", "chin"); });
  EXPECT_EQ(error.kind(), ErrorKind::kValidation);
  EXPECT_EQ(error.key_name(), "contours.chin");
}

TEST(LandmarkInit, EmbeddedSurfacePointAtATriangleCornerProjectsAsThatVertex) {
  const int vertex = rig().landmarks.at("ibug68")[30];  // the nose tip
  int triangle = 0;
  while (rig().triangles[3 * triangle + 1] != vertex) ++triangle;
  LandmarkEmbedding embedding;
  embedding.layout = "nose_tip";
  EmbeddedPoint point;
  point.triangle = triangle;
  point.barycentrics = {1.0f, 0.0f};  // (b1, b2) of the 2nd and 3rd corner
  embedding.points = {point};
  LandmarkCorrespondence by_vertex;
  by_vertex.layout = "nose_tip";
  by_vertex.anchors = {LandmarkAnchor::vertex(vertex)};
  std::mt19937 random(19);
  const Truth truth = random_truth(random, 20);
  const auto embedded = LandmarkInitializer(rig(), camera(), LandmarkCorrespondence::from_embedding(embedding))
                            .project(truth.pose, truth.weights);
  const auto expected = LandmarkInitializer(rig(), camera(), by_vertex).project(truth.pose, truth.weights);
  EXPECT_NEAR(embedded[0][0], expected[0][0], 1e-9);
  EXPECT_NEAR(embedded[0][1], expected[0][1], 1e-9);
}

// A surface point refitted for turned heads (LandmarkEmbedding::by_yaw) sits where the embedding puts it.
TEST(LandmarkInit, PointsRefittedPerYawProjectWhereTheEmbeddingPutsThem) {
  LandmarkEmbedding embedding;
  embedding.layout = "two";
  embedding.topology_hash = rig().topology_hash;
  EmbeddedPoint own, turned;
  own.triangle = 5000;
  own.barycentrics = {0.2f, 0.3f};
  turned.triangle = 6000;
  turned.barycentrics = {0.5f, 0.1f};
  embedding.points = {own, own};
  for (double yaw : {-20.0, 20.0}) embedding.by_yaw.push_back({yaw, {turned, EmbeddedPoint{}}});
  embedding.by_yaw[0].points[0].triangle = 5000;  // from the point's own triangle at -20 to 6000 at +20
  std::mt19937 random(23);
  const Truth truth = random_truth(random, 10);
  const Truth neutral{truth.pose, std::vector<double>(rig().expression_count(), 0.0)};
  const auto pixels = LandmarkInitializer(rig(), camera(), LandmarkCorrespondence::from_embedding(embedding))
                          .project(neutral.pose, neutral.weights);
  const std::vector<float> expected = evaluate_embedding(embedding, rig(), rig().neutral, neutral.pose);
  for (int i = 0; i < 2; ++i) {
    const auto uv = project(camera(), neutral.pose.to_camera({expected[3 * i], expected[3 * i + 1], expected[3 * i + 2]}));
    EXPECT_NEAR(pixels[i][0], uv[0], 1e-3) << i;
    EXPECT_NEAR(pixels[i][1], uv[1], 1e-3) << i;
  }
  LandmarkEmbedding unturned = embedding;
  unturned.by_yaw.clear();
  const std::vector<float> own_points = evaluate_embedding(unturned, rig(), rig().neutral, neutral.pose);
  EXPECT_GT(std::abs(expected[0] - own_points[0]) + std::abs(expected[1] - own_points[1]), 0.1)
      << "the refit moved the first point";
}

TEST(LandmarkInit, AnchorOnATriangleTheRigLacksIsAUsageError) {
  LandmarkCorrespondence correspondence;
  correspondence.layout = "one";
  LandmarkAnchor anchor;
  anchor.triangle = rig().triangle_count();
  correspondence.anchors = {anchor};
  const Error error = test::capture_error([&] { LandmarkInitializer(rig(), camera(), correspondence); });
  EXPECT_EQ(error.kind(), ErrorKind::kUsage);
}

// Central differences of the solver's full residual vector (reprojection, sparsity, mouthClose ≤ jawOpen,
// identity prior) against its Jacobian; the largest difference relative to the column's scale.
double jacobian_disagreement(const LandmarkInitializer& init, const LandmarkObservation& frame,
                             const LandmarkFrameInit& at, const std::vector<double>& identity,
                             const std::vector<double>& jacobian) {
  const std::size_t rows = init.residuals(frame, at, identity, nullptr).size();
  const std::size_t columns = 6 + at.weights.size() + identity.size();
  double worst = 0;
  for (std::size_t c = 0; c < columns; ++c) {
    const double h = c < 6 ? 1e-6 : 1e-5;
    std::vector<double> r[2];
    for (int side = 0; side < 2; ++side) {
      LandmarkFrameInit moved = at;
      std::vector<double> alpha = identity;
      const double step = side ? h : -h;
      if (c < 3) moved.pose.rotation[c] += step;
      else if (c < 6) moved.pose.translation[c - 3] += step;
      else if (c < 6 + at.weights.size()) moved.weights[c - 6] += step;
      else alpha[c - 6 - at.weights.size()] += step;
      r[side] = init.residuals(frame, moved, alpha, nullptr);
      if (r[side].size() != rows) return INFINITY;  // a point changed visibility: no derivative there
    }
    double scale = 1e-3, error = 0;
    for (std::size_t i = 0; i < rows; ++i) {
      const double numeric = (r[1][i] - r[0][i]) / (2 * h);
      scale = std::max(scale, std::abs(numeric));
      error = std::max(error, std::abs(numeric - jacobian[i * columns + c]));
    }
    worst = std::max(worst, error / scale);
  }
  return worst;
}

class LandmarkInitJacobian : public testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 random(13);
    identity_ = random_identity(random);
    const Truth truth = random_truth(random, 30);
    frame_ = observe(truth, identity_, 1, random);
    // Away from the optimum, from the bounds and from the mouthClose = jawOpen kink.
    at_.pose = truth.pose;
    at_.pose.rotation[1] += 0.05;
    at_.pose.translation[0] += 0.5;
    at_.weights.assign(rig().expression_count(), 0.0);
    std::uniform_real_distribution<double> weight(0.05, 0.9);
    for (double& w : at_.weights) w = weight(random);
    at_.weights[rig().expression_index("mouthClose")] = at_.weights[rig().expression_index("jawOpen")] + 0.03;
    for (double& a : identity_) a *= 0.9;
    residuals_ = init_.residuals(frame_, at_, identity_, &jacobian_);
  }

  LandmarkInitializer init_ = initializer();
  std::vector<double> identity_;
  LandmarkObservation frame_;
  LandmarkFrameInit at_;
  std::vector<double> residuals_, jacobian_;
};

TEST_F(LandmarkInitJacobian, MatchesFiniteDifferencesOfTheFullResidual) {
  ASSERT_EQ(jacobian_.size(), residuals_.size() * (6 + 53 + 50));
  const double disagreement = jacobian_disagreement(init_, frame_, at_, identity_, jacobian_);
  std::cout << "largest Jacobian difference relative to its column: " << disagreement << "\n";
  EXPECT_LE(disagreement, 1e-5);
}

TEST_F(LandmarkInitJacobian, ACheckOfAWrongJacobianFails) {
  // The mistake of forgetting the depth term of the perspective division: the t_z column dropped.
  std::vector<double> wrong = jacobian_;
  for (std::size_t row = 0; row < residuals_.size(); ++row) wrong[row * (6 + 53 + 50) + 5] = 0;
  EXPECT_GT(jacobian_disagreement(init_, frame_, at_, identity_, wrong), 1e-2);
}

}  // namespace
}  // namespace facelab
