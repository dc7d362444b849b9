#!/usr/bin/env python3
"""The accuracy benchmark's peer (docs/benchmarks.md): MediaPipe's own answer to "pose and expression".

From the 478 MediaPipe landmarks FaceLab's mediapipe478 plugin tracked (landmarks.json), per actor and
frame:
- expression: MediaPipe FaceLandmarker's blendshape model (52 ARKit coefficients, run by OpenCV dnn from
  ../shared/models/mediapipe/face_blendshapes.onnx) mapped by name onto the rig's ARKit-named expressions
  (MAPPING below; what it cannot express is in docs/benchmarks.md);
- head pose: PnP of MediaPipe's canonical face mesh on the 33 points of its Procrustes basis (the points
  MediaPipe's face-geometry pipeline fits it on), carried into the rig's frame by one fixed similarity from
  the canonical mesh to the rig's neutral, fitted once per rig on those points of the mediapipe478 landmark
  embedding (where each MediaPipe point sits on the rig);
- identity: none (the rig's mean face), as MediaPipe estimates none.
Writes a facelab.solution/1.

    mediapipe_peer.py --shot shot.json --landmarks landmarks.json --embedding EMB.json --out peer.json
"""
import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "gt"))
from rig_mesh import read_topology  # noqa: E402

# face_blendshapes.onnx input: these 146 of the 478 landmarks, in this order (models/mediapipe/README.md).
BLENDSHAPE_POINTS = [int(i) for i in """0 1 4 5 6 7 8 10 13 14 17 21 33 37 39 40 46 52 53 54 55 58 61 63 65 66 67 70
78 80 81 82 84 87 88 91 93 95 103 105 107 109 127 132 133 136 144 145 146 148 149 150 152 153 154 155 157 158 159
160 161 162 163 168 172 173 176 178 181 185 191 195 197 234 246 249 251 263 267 269 270 276 282 283 284 285 288 291
293 295 296 297 300 308 310 311 312 314 317 318 321 323 324 332 334 336 338 356 361 362 365 373 374 375 377 378 379
380 381 382 384 385 386 387 388 389 390 397 398 400 402 405 409 415 454 466 468 469 470 471 472 473 474 475 476
477""".split()]
BLENDSHAPE_NAMES = """_neutral browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff
cheekSquintLeft cheekSquintRight eyeBlinkLeft eyeBlinkRight eyeLookDownLeft eyeLookDownRight eyeLookInLeft
eyeLookInRight eyeLookOutLeft eyeLookOutRight eyeLookUpLeft eyeLookUpRight eyeSquintLeft eyeSquintRight eyeWideLeft
eyeWideRight jawForward jawLeft jawOpen jawRight mouthClose mouthDimpleLeft mouthDimpleRight mouthFrownLeft
mouthFrownRight mouthFunnel mouthLeft mouthLowerDownLeft mouthLowerDownRight mouthPressLeft mouthPressRight
mouthPucker mouthRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthSmileLeft mouthSmileRight
mouthStretchLeft mouthStretchRight mouthUpperUpLeft mouthUpperUpRight noseSneerLeft noseSneerRight""".split()


def ict_name(arkit):
    """ARKit's Left/Right suffix is the subject's side, as ICT's _L/_R: browDownLeft → browDown_L."""
    for side, suffix in (("Left", "_L"), ("Right", "_R")):
        if arkit.endswith(side):
            return arkit[: -len(side)] + suffix
    return arkit


def mapping(rig_expressions):
    """rig expression → the blendshape index that drives it. ARKit's unsided browInnerUp and cheekPuff drive
    both of ICT's sided halves; every other name maps one to one."""
    out = {}
    for i, name in enumerate(BLENDSHAPE_NAMES[1:], start=1):
        ict = ict_name(name)
        targets = [ict] if ict in rig_expressions else [ict + "_L", ict + "_R"]
        for t in targets:
            if t in rig_expressions:
                out[t] = i
    return out


def embedding_points(embedding, rig_json, neutral, cache):
    """Rig-space positions on the neutral of the embedding's surface points (None for contour points)."""
    triangles = read_topology(rig_json, cache)["all"]
    pts = []
    for p in embedding["points"]:
        if "contour" in p or "triangle" not in p:
            pts.append(None)
            continue
        a, b, c = triangles[p["triangle"]]
        b1, b2 = p["barycentrics"]
        pts.append((1 - b1 - b2) * neutral[a] + b1 * neutral[b] + b2 * neutral[c])
    return pts


def similarity(src, dst):
    """Umeyama: s, R, t with dst ≈ s·R·src + t."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    u, d, vt = np.linalg.svd(b.T @ a / len(src))
    e = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        e[2, 2] = -1
    r = u @ e @ vt
    s = np.trace(np.diag(d) @ e) / a.var(0).sum()
    return s, r, md - s * r @ ms


def read_obj_vertices(path):
    return np.array([[float(x) for x in line.split()[1:4]] for line in open(path) if line.startswith("v ")])


R0 = np.diag([1.0, -1.0, -1.0])


def solve_pose(model, image_points, k, guess):
    """PnP (SQPnP, then Levenberg–Marquardt from it or from the previous frame) → (r, t) of DESIGN.md §4."""
    dist = np.zeros(5)
    pts = image_points.astype(np.float64).reshape(-1, 1, 2)
    obj = model.astype(np.float64).reshape(-1, 1, 3)
    if guess is None:
        ok, rvec, tvec = cv2.solvePnP(obj, pts, k, dist, flags=cv2.SOLVEPNP_SQPNP)
    else:
        rvec, tvec = guess
        ok = True
    if not ok:
        return None
    ok, rvec, tvec = cv2.solvePnP(obj, pts, k, dist, rvec.copy(), tvec.copy(), useExtrinsicGuess=True,
                                  flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok or tvec[2, 0] <= 0:
        return None
    rot, _ = cv2.Rodrigues(rvec)
    r, _ = cv2.Rodrigues(rot @ R0)  # R = Exp(r)·R₀, R₀ its own inverse
    return r.ravel(), tvec.ravel(), (rvec, tvec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shot", type=Path, required=True)
    ap.add_argument("--landmarks", type=Path, required=True, help="landmarks.json of the mediapipe478 plugin")
    ap.add_argument("--embedding", type=Path, required=True, help="the rig's mediapipe478 landmark embedding")
    ap.add_argument("--models", type=Path, required=True, help="shared/models/mediapipe")
    ap.add_argument("--cache", type=Path, required=True, help="where the rig's topology is cached")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()

    shot = json.loads(args.shot.read_text())
    lms = json.loads(args.landmarks.read_text())
    if lms["layout"] != "mediapipe478":
        raise SystemExit(f"{args.landmarks}: layout {lms['layout']}, the peer needs mediapipe478")
    cam = shot["camera"]
    w, h = cam["width"], cam["height"]
    fy = cam.get("fy") or (h / 2) / np.tan(np.radians(cam["fov_y_deg"]) / 2)
    fx = cam.get("fx") or fy * cam.get("pixel_aspect", 1.0)
    cx, cy = cam.get("cx", w / 2), cam.get("cy", h / 2)
    k = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)

    net = cv2.dnn.readNetFromONNX(str(args.models / "face_blendshapes.onnx"))
    canonical = read_obj_vertices(args.models / "canonical_face_mesh.obj")
    embedding = json.loads(args.embedding.read_text())

    actors_out = []
    started = time.time()
    frames_done = 0
    for actor in shot["actors"]:
        rig_json = (args.shot.parent / actor["rig"]).resolve()
        rig = json.loads(rig_json.read_text())
        expressions = [e["name"] for e in rig["expressions"]]
        drive = mapping(set(expressions))
        neutral = read_obj_vertices(rig_json.parent / rig["neutral"])
        on_rig = embedding_points(embedding, rig_json, neutral, args.cache)
        # MediaPipe's own rigid basis: the points its face-geometry pipeline fits the canonical mesh on.
        basis = [i for i, _ in json.loads((args.models / "canonical_face_mesh_procrustes.json").read_text())
                 ["procrustes_landmark_basis"] if on_rig[i] is not None]
        s, rot, t = similarity(canonical[basis], np.array([on_rig[i] for i in basis]))
        model = (s * (rot @ canonical.T)).T + t  # MediaPipe's canonical face, in the rig's frame

        frames, guess = [], None
        for f in lms["frames"]:
            face = next((x for x in f["faces"] if x.get("actor") == actor["name"]), None)
            if face is None or any(p is None for p in face["points"][:478]):
                frames.append({"frame": f["frame"], "status": "no_face", "pose": None, "weights": None})
                guess = None
                continue
            pts = np.array([p[:2] for p in face["points"]], dtype=np.float64)
            # OpenCV's dnn reads (1, 146, 2, 1) as the model's 1×146×2 (a (1,146,2) array would be 2-channel).
            net.setInput(np.ascontiguousarray(pts[BLENDSHAPE_POINTS].astype(np.float32).reshape(1, 146, 2, 1)))
            scores = net.forward().ravel()
            pose = solve_pose(model[basis], pts[basis], k, guess)
            if pose is None:
                frames.append({"frame": f["frame"], "status": "failed", "reason": "PnP found no pose",
                               "pose": None, "weights": None})
                guess = None
                continue
            r, tvec, guess = pose
            rm, _ = cv2.Rodrigues(r)
            full = rm @ R0
            matrix = [[*map(float, full[i]), float(tvec[i])] for i in range(3)]
            weights = [float(scores[drive[e]]) if e in drive else 0.0 for e in expressions]
            frames.append({"frame": f["frame"], "status": "ok",
                           "pose": {"rotation": [float(x) for x in r], "translation": [float(x) for x in tvec],
                                    "matrix": matrix},
                           "weights": weights, "light": None, "cost": None, "landmark_error_px": None})
            frames_done += 1
        actors_out.append({"name": actor["name"], "rig": str(rig_json), "rig_hash": "",
                           "expressions": expressions, "identity": [], "albedo": "", "light": None,
                           "frames": frames})
    seconds = (time.time() - started) / max(frames_done, 1)
    solution = {"format": "facelab.solution/1", "shot": str(args.shot.resolve()),
                "producer": f"bench/peer/mediapipe_peer.py (MediaPipe blendshapes + canonical-mesh PnP, "
                            f"OpenCV {cv2.__version__})",
                "camera": {"fx": fx, "fy": fy, "cx": cx, "cy": cy, "width": w, "height": h},
                "actors": actors_out}
    args.out.write_text(json.dumps(solution, indent=2))
    print(json.dumps({"seconds_per_frame": seconds, "frames": frames_done}))


if __name__ == "__main__":
    sys.exit(main())
