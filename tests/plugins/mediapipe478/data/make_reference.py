#!/usr/bin/env python3
"""Writes reference_faces.json: the face box and key landmarks of the shared test images, computed by the
models' own reference pipeline (shared/models/mediapipe/tools/verify_models.py: its anchors, decoding,
weighted NMS, ROI and crop) with two corrections that FaceLab's conventions need (DESIGN.md §4):
the letterbox is undone with the exact scale of the resize (verify_models divides by 128/max(W, H), which
is off by up to 0.6 % when the resized width is rounded), and positions are continuous pixel coordinates
(the crop's affine map is applied to pixel centres, as the plugin does).
Run once by hand with opencv-python-headless 4.6.0.66 and numpy (never by the tests):
    make_reference.py SHARED_DIR > reference_faces.json"""
import json, math, re, sys
import numpy as np, cv2

SHARED = sys.argv[1]
sys.path.insert(0, f"{SHARED}/models/mediapipe/tools")
import verify_models as vm

M = f"{SHARED}/models/mediapipe"
KEY_POINTS = {"nose_tip": 1, "right_eye_outer": 33, "right_eye_inner": 133, "left_eye_inner": 362,
              "left_eye_outer": 263, "mouth_right": 61, "mouth_left": 291, "right_iris": 468, "left_iris": 473}

det = cv2.dnn.readNetFromONNX(f"{M}/face_detection_short_range.onnx")
net = cv2.dnn.readNetFromONNX(f"{M}/face_landmarks_detector.onnx")
out = {"producer": "tests/plugins/mediapipe478/data/make_reference.py (opencv-python-headless %s)" % cv2.__version__,
       "images": {}}
for name in ("astronaut.png", "obama.jpg", "biden.jpg"):
    img = cv2.imread(f"{SHARED}/images/{name}"); H, W = img.shape[:2]
    s = 128 / max(H, W); nw, nh = round(W * s), round(H * s); px, py = (128 - nw) // 2, (128 - nh) // 2
    lb = np.zeros((128, 128, 3), np.uint8); lb[py:py + nh, px:px + nw] = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_AREA)
    det.setInput(cv2.dnn.blobFromImage(lb, 1 / 127.5, (128, 128), (127.5, 127.5, 127.5), swapRB=True))
    reg, cls = det.forward(["regressors", "classificators"])
    dets = vm.decode_blazeface(reg, cls, vm.ssd_anchors_short_range())
    unlb = lambda p: (np.asarray(p, np.float64).reshape(-1, 2) * 128 - [px, py]) * [W / nw, H / nh]
    score, box, kps = dets[0]
    b, k = unlb(box), unlb(kps)
    cx, cy = b.mean(0); size = (b[1] - b[0]).max() * 1.5; rot = vm.rotation(k[0], k[1])
    A = vm.crop_to_image(cx, cy, size, rot, 256)            # continuous crop -> continuous image
    A_index = A.copy(); A_index[:, 2] += A[:, :2] @ [0.5, 0.5] - 0.5   # pixel index -> pixel index
    net.setInput(cv2.dnn.blobFromImage(vm.crop(img, A_index, 256), 1 / 255.0, (256, 256), (0, 0, 0), swapRB=True))
    lm, flag, _ = net.forward(["Identity", "Identity_1", "Identity_2"])
    P = vm.to_image(lm.reshape(478, 3), A)
    out["images"][name] = {
        "faces": len(dets), "score": round(float(score), 4), "box": [round(float(v), 2) for v in b.ravel()],
        "presence": round(1 / (1 + math.exp(-float(flag.ravel()[0]))), 4),
        "points": {key: [round(float(v), 2) for v in P[i]] for key, i in KEY_POINTS.items()}}
# One line per number list, so that a diff of this file reads point by point.
print(re.sub(r"\[\s+([-\d.,\s]+?)\s+\]", lambda m: "[" + re.sub(r"\s+", " ", m.group(1)) + "]", json.dumps(out, indent=1)))
