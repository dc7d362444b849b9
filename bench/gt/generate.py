#!/usr/bin/env python3
"""Path-traced ground truth for the accuracy benchmark (issue 12, docs/benchmarks.md).

Each case is a performance drawn by `facelab_batch synth` (identity over all of the rig's modes, sparse
expression curves, head motion, skin-like per-vertex albedo), evaluated by the engine's rig twin
(`bench_gt_mesh`) and rendered by Mitsuba 3: principled skin with specular, eyes, teeth and mouth interior
from the OBJ's material groups, an environment map, and in the hard cases a key light with cast shadows, a
textured background, defocus and sensor noise. It writes, per case, shot.json, plates/plate.####.exr
(float32, linear) and gt.json (facelab.solution/1) in DESIGN.md §4's conventions, and checks them: the
rig's iBUG-68 landmark vertices, projected with the shot's intrinsics, must land on those vertices in a
position render (< 0.5 px), else the case fails loudly.

    generate.py --build BUILD --rig RIG --out CACHE [--case NAME]... [--force]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from rig_mesh import read_topology

HERE = Path(__file__).resolve().parent
CONVENTION_TOLERANCE_PX = 0.5
# Bumped whenever the generator changes what it writes, so cached cases are made again.
GENERATOR_REVISION = 2

# Every case: the synth performance (seed, frames, yaw, plate), how far the face is pushed back, the light
# and the camera. Sample counts and sizes keep all cases within ~30 minutes on 2 cores.
CASES = {
    "frontal": dict(seed=101, frames=16, yaw=0, yaw_range=15, size=(640, 480), fov=30, distance=1.0, actors=1,
                    key_light=False, background=False, aperture_cm=0.0, noise=0.0, spp=25),
    "profile": dict(seed=202, frames=16, yaw=50, yaw_range=15, size=(640, 480), fov=30, distance=1.0, actors=1,
                    key_light=True, background=True, aperture_cm=0.0, noise=0.004, spp=16),
    "distant": dict(seed=303, frames=12, yaw=10, yaw_range=15, size=(800, 450), fov=30, distance=1.35, actors=1,
                    key_light=True, background=True, aperture_cm=1.2, noise=0.006, spp=9),
    "two_actors": dict(seed=404, frames=12, yaw=0, yaw_range=15, size=(640, 480), fov=30, distance=1.0, actors=2,
                       key_light=True, background=True, aperture_cm=0.0, noise=0.004, spp=9),
}

# BSDF per OBJ material group (usemtl); colours come from the actor's per-vertex albedo. Cards that are
# transparent in production (tear line, eye blend, occlusion shadow, lashes) are left out.
MATERIALS = {
    "M_Face": dict(roughness=0.45, specular=0.5),
    "M_BackHead": dict(roughness=0.5, specular=0.4),
    "M_GumsTongue": dict(roughness=0.3, specular=0.5),
    "M_Teeth": dict(roughness=0.25, specular=0.5),
    "M_ScleraLeft": dict(roughness=0.05, specular=0.6),
    "M_ScleraRight": dict(roughness=0.05, specular=0.6),
    "M_IrisLeft": dict(roughness=0.05, specular=0.6),
    "M_IrisRight": dict(roughness=0.05, specular=0.6),
}
# Inside the back-head group: the mouth socket and eye sockets are interiors, rougher and darker in the
# albedo already; they get their own BSDF so the mouth reads as a cavity.
INTERIOR_REGIONS = ("mouth_socket", "eye_socket_left", "eye_socket_right")


def log(msg):
    print(f"[gt] {msg}", flush=True)


def run(cmd, **kw):
    log(" ".join(str(c) for c in cmd))
    subprocess.run([str(c) for c in cmd], check=True, **kw)


def read_albedo(path, vertex_count):
    """docs/formats.md: vertex i is pixel (i mod 256, i div 256) of a float32 RGB EXR 256 wide."""
    import mitsuba as mi
    image = np.array(mi.Bitmap(str(path)), dtype=np.float32)
    return image.reshape(-1, image.shape[-1])[:vertex_count, :3]


# ---------------------------------------------------------------- scene

def environment_map(seed):
    """A soft studio-like sky: brighter above, a warm floor, and one large soft window to the side."""
    rng = np.random.default_rng(seed)
    h, w = 64, 128
    theta = (np.arange(h) + 0.5) / h * np.pi           # 0 at the top
    phi = (np.arange(w) + 0.5) / w * 2 * np.pi
    up = np.cos(theta)[:, None] * np.ones((1, w))
    sky = np.array([0.75, 0.8, 0.9]) * (0.55 + 0.45 * np.clip(up, 0, 1))[..., None]
    floor = np.array([0.35, 0.3, 0.25]) * np.ones((h, w, 1))
    env = np.where(up[..., None] > 0, sky, floor)
    centre = rng.uniform(0, 2 * np.pi)
    dphi = np.angle(np.exp(1j * (phi[None, :] - centre)))
    window = np.exp(-(dphi ** 2) / 0.3 - ((theta[:, None] - 1.1) ** 2) / 0.2)
    env = env + 2.5 * window[..., None] * np.array([1.0, 0.97, 0.92])
    return env.astype(np.float32)


def background_texture(seed):
    """A textured wall: blotchy low-frequency colour with a brick-like grid, so the background has edges."""
    rng = np.random.default_rng(seed)
    n = 256
    noise = rng.normal(size=(n // 16, n // 16, 3))
    blotch = np.kron(noise, np.ones((16, 16, 1)))
    kernel = np.ones(9) / 9
    for axis in (0, 1):
        blotch = np.apply_along_axis(lambda m: np.convolve(m, kernel, mode="same"), axis, blotch)
    y, x = np.mgrid[0:n, 0:n]
    mortar = ((y % 32) < 3) | (((x + 32 * ((y // 32) % 2)) % 64) < 3)
    wall = np.array([0.45, 0.35, 0.28]) + 0.08 * blotch
    wall[mortar] = [0.7, 0.7, 0.66]
    return np.clip(wall, 0.02, 0.95).astype(np.float32)


def write_ply(path, positions, triangles, colours):
    """A binary PLY with float r, g, b per vertex: Mitsuba loads them as the `vertex_color` attribute and
    computes smooth vertex normals."""
    vert = np.zeros(len(positions), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"),
                                           ("r", "<f4"), ("g", "<f4"), ("b", "<f4")])
    vert["x"], vert["y"], vert["z"] = positions.T
    vert["r"], vert["g"], vert["b"] = colours.T
    face = np.zeros(len(triangles), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    face["n"], face["i"] = 3, triangles
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(positions)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property float r\nproperty float g\nproperty float b\n"
              f"element face {len(triangles)}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(vert.tobytes())
        f.write(face.tobytes())


def actor_meshes(folder, actor, positions, albedo, topology, regions):
    """One PLY per material group, with per-vertex colour, and its BSDF: scene dict entries."""
    shapes = {}
    interior = np.zeros(len(positions), dtype=bool)
    for name in INTERIOR_REGIONS:
        r = regions[name]["vertices"]
        interior[r[0]:r[1] + 1] = True
    for group, params in MATERIALS.items():
        tris = topology[group]
        parts = [("", tris)]
        if group == "M_BackHead":
            inside = interior[tris].all(axis=1)
            parts = [("", tris[~inside]), ("_interior", tris[inside])]
        for suffix, t in parts:
            if len(t) == 0:
                continue
            used, remap = np.unique(t, return_inverse=True)
            path = folder / f"{actor}_{group}{suffix}.ply"
            write_ply(path, positions[used], remap.reshape(-1, 3), albedo[used])
            rough = 0.8 if suffix else params["roughness"]
            spec = 0.2 if suffix else params["specular"]
            shapes[f"{actor}_{group}{suffix}"] = {
                "type": "ply", "filename": str(path),
                "bsdf": {"type": "principled", "base_color": {"type": "mesh_attribute", "name": "vertex_color"},
                         "roughness": rough, "specular": spec}}
    return shapes


def sensor_dict(case, width, height, fov_y, focus_cm, aperture_cm, spp, position_film):
    # The shot's camera is OpenCV's (+x right, +y down, +z forward) and the scene is built in it: the
    # sensor sits at the origin looking along +z with image-up = -y. The convention check proves it.
    import mitsuba as mi
    to_world = mi.ScalarTransform4f().look_at(origin=[0, 0, 0], target=[0, 0, 1], up=[0, -1, 0])
    film = {"type": "hdrfilm", "width": width, "height": height, "pixel_format": "rgb",
            "component_format": "float32", "rfilter": {"type": "box"}}
    sensor = {"type": "perspective", "fov": fov_y, "fov_axis": "y", "to_world": to_world,
              "near_clip": 1.0, "far_clip": 10000.0, "film": film,
              "sampler": {"type": "stratified" if not position_film else "independent", "sample_count": spp,
                          "seed": case["seed"]}}
    if aperture_cm > 0 and not position_film:
        sensor.update(type="thinlens", aperture_radius=aperture_cm, focus_distance=focus_cm)
    return sensor


def build_scene(mi, case, frame_meshes, fov_y, depth_cm, integrator, position_film=False):
    width, height = case["size"]
    scene = {"type": "scene", "integrator": integrator}
    # Focus a little in front of the face: the distant case's face is softly out of focus, the wall more.
    scene["sensor"] = sensor_dict(case, width, height, fov_y, 0.9 * depth_cm, case["aperture_cm"], case["spp"],
                                  position_film)
    env = mi.Bitmap(environment_map(case["seed"]))
    scene["env"] = {"type": "envmap", "bitmap": env, "scale": 1.0,
                    "to_world": mi.ScalarTransform4f().rotate([1, 0, 0], 180)}
    if case["key_light"]:
        # From the upper left of the camera, slightly behind it: hard shadows of the nose and brows.
        scene["key"] = {"type": "directional", "direction": [0.55, 0.5, 0.65],
                        "irradiance": {"type": "rgb", "value": [2.2, 2.1, 1.95]}}
    if case["background"]:
        wall_z = depth_cm + 45.0
        half_h = wall_z * np.tan(np.radians(fov_y) / 2) * 1.3
        half_w = half_h * width / height
        tex = mi.Bitmap(background_texture(case["seed"]))
        scene["wall"] = {"type": "rectangle",
                         # A rectangle faces +z: turned about x to face the camera (its BSDF is one-sided).
                         "to_world": mi.ScalarTransform4f().translate([0, 0, wall_z]).rotate([1, 0, 0], 180)
                                     .scale([half_w, half_h, 1]),
                         "bsdf": {"type": "diffuse", "reflectance": {"type": "bitmap", "bitmap": tex,
                                                                     "raw": True, "filter_type": "bilinear"}}}
    for shapes in frame_meshes.values():
        scene.update(shapes)
    return mi.load_dict(scene)


# ---------------------------------------------------------------- camera-convention check

def project(points, k):
    return np.stack([k["fx"] * points[:, 0] / points[:, 2] + k["cx"],
                     k["fy"] * points[:, 1] / points[:, 2] + k["cy"]], axis=1)


def bilinear(image, uv):
    """Samples at continuous pixel coordinates (DESIGN.md §4: texel index floor(u - 1/2))."""
    h, w = image.shape[:2]
    x, y = uv[:, 0] - 0.5, uv[:, 1] - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0, y0 = np.clip(x0, 0, w - 2), np.clip(y0, 0, h - 2)
    return ((1 - fx) * (1 - fy) * image[y0, x0] + fx * (1 - fy) * image[y0, x0 + 1] +
            (1 - fx) * fy * image[y0 + 1, x0] + fx * fy * image[y0 + 1, x0 + 1])


def convention_check(mi, case, frame_meshes, fov_y, depth_cm, camera, landmarks):
    """Renders camera-space positions (box filter, pinhole) and reads them at each landmark vertex's
    projection by the shot's intrinsics. Where the render shows that vertex (the surface read there is
    within 0.3 cm of it), the projection of what it shows must be within 0.5 px of where it was read:
    a flipped axis, a half-pixel shift or a wrong field of view fails by pixels."""
    integrator = {"type": "aov", "aovs": "p:position"}
    position_case = dict(case, spp=64)
    scene = build_scene(mi, position_case, frame_meshes, fov_y, depth_cm, integrator, position_film=True)
    image = np.array(mi.render(scene), dtype=np.float64)
    pos = image[..., -3:]
    errors, shown = [], 0
    for actor, points in landmarks.items():
        uv = project(points, camera)
        seen = bilinear(pos, uv)
        near = np.linalg.norm(seen - points, axis=1) < 0.3
        shown += int(near.sum())
        if near.any():
            errors.extend(np.linalg.norm(project(seen[near], camera) - uv[near], axis=1).tolist())
    if shown < 20:
        raise SystemExit(f"camera-convention check: only {shown} landmark vertices are visible in the position "
                         "render: the scene is not where the shot's camera looks")
    worst = float(np.max(errors))
    if worst >= CONVENTION_TOLERANCE_PX:
        raise SystemExit(f"camera-convention check FAILED: landmark vertices land up to {worst:.3f} px from "
                         f"their projection (tolerance {CONVENTION_TOLERANCE_PX} px)")
    return {"landmarks_checked": shown, "max_px": worst, "mean_px": float(np.mean(errors))}


# ---------------------------------------------------------------- one case

def make_case(name, case, args):
    import mitsuba as mi
    out = args.out / name
    stamp = out / "generated.json"
    if stamp.exists() and not args.force:
        meta = json.loads(stamp.read_text())
        if meta.get("revision") == GENERATOR_REVISION and meta.get("case") == json.loads(json.dumps(case)):
            log(f"{name}: cached in {out}")
            return meta
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    started = time.time()
    rig_json = Path(os.path.abspath(args.rig))
    synth = out / "synth"
    width, height = case["size"]
    run([args.facelab_batch, "synth", "--rig", rig_json, "--out", synth, "--frames", case["frames"],
         "--seed", case["seed"], "--yaw", case["yaw"], "--yaw-range", case["yaw_range"],
         "--size", f"{width}x{height}", "--fov", case["fov"], "--noise", 0, "--actors", case["actors"]],
        stdout=subprocess.DEVNULL)
    gt = json.loads((synth / "gt.json").read_text())
    shot = json.loads((synth / "shot.json").read_text())
    rig_desc = json.loads(rig_json.read_text())

    # Push the heads back along their line of sight: the face shrinks about the principal point.
    for actor in gt["actors"]:
        actor["rig"] = str(rig_json)
        actor.pop("light", None)  # a path-traced light has no SH truth
        albedo_src = synth / actor["albedo"]
        shutil.copy(albedo_src, out / albedo_src.name)
        for f in actor["frames"]:
            if f["status"] != "ok":
                continue
            f["pose"]["translation"] = [c * case["distance"] for c in f["pose"]["translation"]]
            for row, t in zip(f["pose"]["matrix"], f["pose"]["translation"]):
                row[3] = t
            f["light"] = None
    gt["shot"] = "shot.json"
    gt["producer"] = f"bench/gt/generate.py {GENERATOR_REVISION} (Mitsuba {mi.__version__})"
    (out / "gt.json").write_text(json.dumps(gt, indent=2))

    meshes_dir = args.cache / "meshes" / name
    run([args.mesh_tool, "--truth", out / "gt.json", "--out", meshes_dir], stdout=subprocess.DEVNULL)
    meshes = json.loads((meshes_dir / "meshes.json").read_text())
    vertex_count = meshes["vertex_count"]
    topology = read_topology(rig_json, args.cache)
    camera = gt["camera"]
    fov_y = float(np.degrees(2 * np.arctan(camera["height"] / 2 / camera["fy"])))
    if abs(camera["cx"] - camera["width"] / 2) > 1e-6 or abs(camera["cy"] - camera["height"] / 2) > 1e-6:
        raise SystemExit("the generator renders centred principal points only")

    per_actor = {}
    for actor, m in zip(gt["actors"], meshes["actors"]):
        verts = np.fromfile(meshes_dir / m["file"], dtype=np.float32).reshape(len(m["frames"]), vertex_count, 3)
        per_actor[actor["name"]] = (verts, read_albedo(out / Path(actor["albedo"]).name, vertex_count), m["frames"])
    frames = per_actor[gt["actors"][0]["name"]][2]
    ibug = rig_desc["landmarks"]["ibug68"]

    plates = out / "plates"
    plates.mkdir()
    rng = np.random.default_rng(case["seed"])
    work = args.cache / "ply" / name
    work.mkdir(parents=True, exist_ok=True)
    check = None
    render_s = []
    for i, frame in enumerate(frames):
        frame_meshes = {a: actor_meshes(work, a, v[i], alb, topology, rig_desc["regions"])
                        for a, (v, alb, _) in per_actor.items()}
        depth = float(np.mean([v[i][ibug, 2].mean() for v, _, _ in per_actor.values()]))
        if i == 0:
            landmarks = {a: v[i][ibug].astype(np.float64) for a, (v, _, _) in per_actor.items()}
            check = convention_check(mi, case, frame_meshes, fov_y, depth, camera, landmarks)
            log(f"{name}: camera convention ok: {check['landmarks_checked']} landmark vertices within "
                f"{check['max_px']:.3f} px (mean {check['mean_px']:.3f})")
        t0 = time.time()
        scene = build_scene(mi, case, frame_meshes, fov_y, depth, {"type": "path", "max_depth": 6})
        image = np.array(mi.render(scene), dtype=np.float32)[..., :3]
        if case["noise"] > 0:
            image = image + rng.normal(0, case["noise"], image.shape).astype(np.float32)
        mi.Bitmap(image, mi.Bitmap.PixelFormat.RGB).write(str(plates / f"plate.{frame:04d}.exr"))
        render_s.append(time.time() - t0)
        log(f"{name}: frame {frame} rendered in {render_s[-1]:.1f} s")

    # The shot: synth's, with the path-traced plates and hint boxes around the landmarks as rendered.
    shot["plates"]["path"] = "plates/plate.%04d.exr"
    shot["plates"]["colorspace"] = "linear"
    shot["name"] = f"gt_{name}"
    for actor in shot["actors"]:
        actor["rig"] = str(rig_json)
        actor["landmarks"] = {"plugin": "mediapipe478"}
        actor.pop("specular", None)  # synth's Lambertian skin: the solve's default lobe is what it should meet
        verts, _, fr = per_actor[actor["name"]]
        hint = actor["hint"]["frame"] if "hint" in actor else fr[0]
        uv = project(verts[fr.index(hint)][ibug].astype(np.float64), camera)
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        pad = 0.1 * (hi - lo)
        actor["hint"] = {"frame": hint, "box": [float(lo[0] - pad[0]), float(lo[1] - pad[1]),
                                                float(hi[0] + pad[0]), float(hi[1] + pad[1])]}
    (out / "shot.json").write_text(json.dumps(shot, indent=2))
    shutil.rmtree(synth)
    face_px = []
    for a, (v, _, _) in per_actor.items():
        uv = project(v[0][ibug].astype(np.float64), camera)
        face_px.append(float(uv[:, 1].max() - uv[:, 1].min()))
    meta = {"revision": GENERATOR_REVISION, "case": case, "frames": frames, "convention_check": check,
            "render_s_per_frame": float(np.mean(render_s)), "total_s": time.time() - started,
            "face_height_px": face_px, "mitsuba": mi.__version__}
    stamp.write_text(json.dumps(meta, indent=2))
    log(f"{name}: {len(frames)} frames in {meta['total_s']:.0f} s ({meta['render_s_per_frame']:.1f} s/frame)")
    return meta


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", type=Path, required=True, help="the CMake build folder")
    parser.add_argument("--rig", type=Path, required=True, help="rig.json of the ICT rig")
    parser.add_argument("--out", type=Path, required=True, help="where the cases go (outside the tree)")
    parser.add_argument("--case", action="append", choices=sorted(CASES), help="only these cases")
    parser.add_argument("--frames", type=int, help="fewer frames per case (a quick look)")
    parser.add_argument("--force", action="store_true", help="render again even if cached")
    args = parser.parse_args()
    args.facelab_batch = args.build / "bin/facelab_batch"
    args.mesh_tool = args.build / "bench/gt/bench_gt_mesh"
    args.cache = args.out / ".work"
    for tool in (args.facelab_batch, args.mesh_tool):
        if not tool.exists():
            raise SystemExit(f"{tool} is missing: build the project first (cmake --build {args.build})")
    import mitsuba as mi
    # The scalar variant renders image blocks on every core; the LLVM variant's JIT fails to compile its
    # kernels with Debian 12's LLVM 15 (and refuses LLVM 14).
    mi.set_variant("scalar_rgb")
    summary = {}
    for name in args.case or list(CASES):
        case = dict(CASES[name])
        if args.frames:
            case["frames"] = args.frames
        summary[name] = make_case(name, case, args)
    print(json.dumps({k: {"frames": len(v["frames"]), "convention_max_px": v["convention_check"]["max_px"],
                          "s_per_frame": v["render_s_per_frame"], "face_height_px": v["face_height_px"]}
                      for k, v in summary.items()}, indent=2))


if __name__ == "__main__":
    sys.exit(main())
