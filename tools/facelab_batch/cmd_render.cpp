// facelab_batch render: review renders of a solution over its shot's plates (DESIGN.md §8).
#include <iostream>
#include <string>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/review_render.h"
#include "facelab/shot.h"
#include "facelab/solution.h"

namespace facelab::cli {
namespace {

constexpr const char* kHelp = R"(usage: facelab_batch render SHOT --solution SOLUTION --out DIR [options]

Renders every actor of SOLUTION (facelab.solution/1, e.g. a solve's solution.json or a synthetic gt.json)
over the plates of SHOT, per frame:
  DIR/<actor>.shaded.####.png   the shaded fitted mesh blended over the plate, iBUG-68 landmarks drawn
                                (filled: seen by the camera, hollow: hidden by the head)
  DIR/<actor>.wire.####.png     the wireframe of the triangles the camera sees over the plate, landmarks
  DIR/<actor>.####.exr          multi-layer: R,G,B,A (render), depth.Z (camera z), triangle.id (UINT,
                                index + 1), mask.Y, residual.R/G/B (plate - render); display window the
                                plate, data window the rendered region
Frames the solution has no ok pose for are skipped. A solution without albedo renders grey; one without
light gets a frontal key light. A key light in the solution (the frame's, else the actor's) casts its shadows.

options:
  --solution FILE    the solution to render
  --out DIR          output folder (created)
  --frames A-B       inclusive plate frame range (default: the shot's frames)
  --format png|jpg   8-bit image format (default png); images are sRGB-encoded
)";

}  // namespace

int run_render(const std::vector<std::string>& args, const GlobalOptions& global) {
  const Arguments a(args, {"solution", "out", "frames", "format"}, {"help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const Shot shot = read_shot(a.one_positional("SHOT"));
  const auto solution_file = a.value("solution");
  const auto out = a.value("out");
  if (!solution_file) throw Error(ErrorKind::kUsage, "render needs --solution FILE (see 'render --help')");
  if (!out) throw Error(ErrorKind::kUsage, "render needs --out DIR (see 'render --help')");

  ReviewOptions options;
  options.out = *out;
  options.frames = a.frame_range("frames");
  const std::string format = a.value_or("format", "png");
  if (format == "png") options.format = ReviewImageFormat::kPng;
  else if (format == "jpg" || format == "jpeg") options.format = ReviewImageFormat::kJpeg;
  else throw Error(ErrorKind::kUsage, "--format " + format + ": expected png or jpg");

  const Solution solution = read_solution(*solution_file);
  compute::Context context(global.device);
  const ReviewSummary summary = render_review(context, shot, solution, *solution_file, options);
  std::cout << "rendered " << summary.rendered << " (frame, actor) pairs into " << options.out.string();
  if (summary.skipped > 0) std::cout << "; skipped " << summary.skipped << " without an ok solution";
  std::cout << "\n";
  return kExitOk;
}

}  // namespace facelab::cli
