// facelab_batch synth: a synthetic shot with ground truth (DESIGN.md §10).
#include <array>
#include <cstdio>
#include <iostream>
#include <string>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/synth.h"

namespace facelab::cli {
namespace {

constexpr const char* kHelp = R"(usage: facelab_batch synth --rig RIG --out DIR [options]

Renders a synthetic performance of RIG with FaceLab's own renderer and writes a shot whose answer is known:
  DIR/shot.json               facelab.shot/1: the plates (linear), the camera, the actors (identity
                              unknown, hint box from frame 1)
  DIR/plates/plate.####.exr   float32 linear RGB plates with sensor noise, frames numbered from 1
  DIR/gt.json                 facelab.solution/1 ground truth: per frame pose and weights; the actor's
                              identity, light (and key light with --key-shadows) and albedo
  DIR/actor1.albedo.exr       the per-vertex albedo (docs/formats.md), one per actor
  DIR/clean/plate.####.exr    the plates before noise (with --keep-clean)

The performance: sparse smooth expression curves, blinks every 2-5 s, speech-like jaw motion, smooth head
motion; the actor: a random identity, skin-like albedo with darker lips and brows and a few makeup dots, a
key/fill/ambient SH light. Everything follows from --seed.
Several actors (--actors N) stand side by side, each with its own identity, albedo and performance, head
centres spread evenly across the plate (two: at +-25% of its width), each 1.25x farther than the one before;
they are rendered one by one and composited nearest first per pixel (a depth test between actors). With
--cross they move across the plate and swap sides over the shot, the farther passing behind the nearer.

options:
  --rig RIG              rig.json (facelab.rig/1)
  --out DIR              output folder (created; earlier plates there are replaced)
  --frames N             frames to render (default 48, at 24 fps)
  --seed S               random seed (default 1)
  --yaw DEG              the head's mean yaw, positive turning the face toward the image's left (default 0;
                         60: a profile; framed about the landmarks' centre)
  --yaw-range DEG        head yaw within +-DEG of --yaw (default 20; pitch within +-min(DEG, 8), roll
                         +-min(DEG, 4))
  --size WxH             plate size in pixels (default 640x480)
  --fov DEG              vertical field of view (default 30)
  --noise SIGMA          Gaussian sensor noise in linear units (default 0.005; 0 for none)
  --specular S           the skin's specular lobe scale, written into the shot and the truth (default 0:
                         Lambertian skin; 1: skin's Fresnel reflectance, the solve's default for a shot
                         without one)
  --identity-modes N     identity modes drawn from N(0, stddev) (default: all the rig's; 0: its neutral)
  --actors N             actors in the shot (default 1; at most 8), named actor1, actor2, ...
  --cross                the actors swap sides over the shot
  --keep-clean           also write the plates before noise
  --key-shadows          render the key light as a directional key with its cast shadows (nose, brows)
                         rather than folded into the SH light, which keeps the fill and ambient; the key
                         goes into gt.json (default off: the key folded in, no cast shadows)
)";

std::array<int, 2> parse_size(const std::string& text) {
  int width = 0, height = 0;
  char x = 0, tail = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &tail) != 3 || (x != 'x' && x != 'X'))
    throw Error(ErrorKind::kUsage, "--size " + text + ": expected WxH, e.g. 640x480");
  return {width, height};
}

}  // namespace

int run_synth(const std::vector<std::string>& args, const GlobalOptions& global) {
  const Arguments a(args, {"rig", "out", "frames", "seed", "yaw", "yaw-range", "size", "fov", "noise",
                     "specular", "identity-modes", "actors"},
                    {"keep-clean", "cross", "key-shadows", "help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  if (!a.positional().empty()) throw Error(ErrorKind::kUsage, "synth takes no positional argument: " + a.positional()[0]);
  const auto rig = a.value("rig");
  const auto out = a.value("out");
  if (!rig) throw Error(ErrorKind::kUsage, "synth needs --rig RIG (see 'synth --help')");
  if (!out) throw Error(ErrorKind::kUsage, "synth needs --out DIR (see 'synth --help')");

  SynthOptions options;
  options.rig = *rig;
  options.out = *out;
  options.frames = a.int_or("frames", options.frames);
  options.seed = static_cast<std::uint64_t>(a.int_or("seed", 1));
  options.yaw_deg = a.number_or("yaw", options.yaw_deg);
  options.yaw_range_deg = a.number_or("yaw-range", options.yaw_range_deg);
  if (const auto v = a.value("size")) {
    const std::array<int, 2> size = parse_size(*v);
    options.width = size[0];
    options.height = size[1];
  }
  options.fov_y_deg = a.number_or("fov", options.fov_y_deg);
  options.noise_sigma = a.number_or("noise", options.noise_sigma);
  options.specular = a.number_or("specular", options.specular);
  options.identity_modes = a.int_or("identity-modes", -1);
  options.keep_clean = a.flag("keep-clean");
  options.actors = a.int_or("actors", 1);
  options.cross = a.flag("cross");
  options.key_shadows = a.flag("key-shadows");

  compute::Context context(global.device);
  const SynthResult result = synthesise_shot(context, options);
  std::cout << "wrote " << result.frames << " frames of " << options.actors << (options.actors == 1 ? " actor (" : " actors (")
            << options.width << "x" << options.height << ", "
            << result.render_ms << " ms per frame to render on " << context.device().name << ")\n"
            << "  shot          " << result.shot.string() << "\n"
            << "  ground truth  " << result.ground_truth.string() << "\n"
            << "  plates        " << result.plates.string() << "\n";
  if (!result.clean_plates.empty()) std::cout << "  clean plates  " << result.clean_plates.string() << "\n";
  return kExitOk;
}

}  // namespace facelab::cli
