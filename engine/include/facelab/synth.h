// Synthetic shots with ground truth (DESIGN.md §10): a generated performance of a rig with a random actor
// (identity, skin-like albedo, SH light), rendered with FaceLab's own image model and written as shot.json,
// a float32 EXR plate sequence and gt.json (facelab.solution/1), so tests and benchmarks have exact answers.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/key_light.h"
#include "facelab/plates.h"
#include "facelab/rig.h"
#include "facelab/shading.h"

namespace facelab {

struct SynthOptions {
  std::filesystem::path rig;     // rig.json
  std::filesystem::path out;     // the shot's folder (created)
  std::string name = "synthetic";
  std::string actor = "actor1";  // the single actor's name; several actors are actor1, actor2, ...
  // Actors side by side, each with its own identity, albedo and performance (drawn from the seed and its
  // index; the first is the single actor's), head centres spread evenly across the plate (two: at ±25% of
  // its width) and each farther than the one before (1.25× the distance), depth-tested against each other.
  int actors = 1;
  bool cross = false;            // actors move across the plate over the shot and swap sides
  int frames = 48;
  double fps = 24.0;
  std::uint64_t seed = 1;
  double yaw_deg = 0.0;           // the head's mean yaw (60: a profile); the motion stays within ±yaw_range_deg of it
  double yaw_range_deg = 20.0;
  int width = 640, height = 480;
  double fov_y_deg = 30.0;
  double face_height = 0.35;     // the neutral's brows-to-chin height (iBUG-68 landmarks) / plate height
  double noise_sigma = 0.005;    // Gaussian sensor noise, linear units, per pixel and channel
  double specular = 0.0;         // the actors' specular lobe scale (docs/design.md §5; 1: skin's), written
                                 // into the shot, so that the solve's model is the plates' exactly
  int identity_modes = -1;       // identity modes drawn N(0, stddev): -1 all the rig's, 0 none (the neutral)
  bool keep_clean = false;       // also write the plates before noise as clean/plate.%04d.exr
  // Render the key of key_fill_light as a KeyLight with its cast shadows (the nose's, the brows') rather than
  // folded into the SH light, which keeps the fill and ambient (key_and_fill_light); the key is written into
  // gt.json beside the light. Off by default, so that shots without it stay as they were, bit for bit.
  bool key_shadows = false;
};

// What synthesise_shot wrote.
struct SynthResult {
  std::filesystem::path shot, ground_truth, albedo;  // albedo: the first actor's
  std::vector<std::filesystem::path> albedos;        // every actor's, in the shot's order
  std::filesystem::path plates, clean_plates;  // sequence patterns; clean_plates empty without keep_clean
  int frames = 0;
  double render_ms = 0;  // mean per frame: rig evaluation, normals, rasterisation, shading, read back
};

// Renders and writes the shot: DIR/plates/plate.%04d.exr (frames from 1, float32 linear RGB), DIR/shot.json
// (plates linear; the camera from fov_y_deg; the actors, identity "unknown", each with a hint box around
// its projected iBUG-68 landmarks of frame 1), DIR/gt.json (per actor and frame pose, weights, status ok
// (also where another actor hides it); the actor's identity, the shared light, the key light with key_shadows,
// and its albedo DIR/<actor>.albedo.exr). Each actor is rendered on its own and composited nearest first per pixel by
// its visibility buffer's depth. Logs one line per frame. Errors: a bad option is Error(kUsage); the rig's
// and files' errors propagate.
SynthResult synthesise_shot(compute::Context& context, const SynthOptions& options);

// The pieces, for tests and other generators. Each is deterministic in its seed.

// Skin-like linear RGB albedo, 3 floats per rig vertex: a random skin tone with low-frequency variation,
// darker lips and brows (found from the iBUG-68 lip outline and brow landmarks on the neutral), a few small
// dark makeup dots on the face (photometric texture for the solver), and plausible colours for the mouth
// interior, teeth, eye sockets and eyeballs (sclera, iris, pupil) where the rig names those regions.
std::vector<float> skin_albedo(const Rig& rig, std::uint64_t seed);

// The SH light of a distant light in camera-space direction `towards` (from the surface to the light): a
// surface facing it shades as albedo·strength·tint, up to the band-2 truncation of the cosine lobe.
ShLight directional_light(const std::array<float, 3>& towards, float strength, const std::array<float, 3>& tint);

// A key light from above one side of the camera, a dimmer cooler fill from the other side and an ambient
// term, as the SH light of shading.h (irradiance/π folded in).
ShLight key_fill_light(std::uint64_t seed);

// The same lights with the key apart, so that it can cast shadows: the key as a KeyLight whose unshadowed light
// is the folded key's up to its band-2 truncation (the SH bands 0–2 of the two are equal), and the SH light of
// the fill and ambient alone.
struct KeyAndFillLight {
  KeyLight key;
  ShLight fill;
};
KeyAndFillLight key_and_fill_light(std::uint64_t seed);

// The smooth vertical gradient synthetic plates are composited over (the same for every frame and seed).
Image synthetic_background(int width, int height);

// Adds N(0, sigma²) to every value, from a generator seeded by (seed, frame).
void add_sensor_noise(Image& image, double sigma, std::uint64_t seed, int frame);

// The camera-space translation that frames the neutral rig with its iBUG-68 landmarks centred on the plate,
// spanning face_height of its height, looking into the camera, or turned by yaw_deg (as PerformanceFrame's)
// about the vertical through the landmarks' centre, which stays where it is at yaw 0: a profile stays framed.
// Error(kValidation) without ibug68.
Vec3 framing_translation(const Rig& rig, const Intrinsics& camera, double face_height, double yaw_deg = 0.0);

}  // namespace facelab
