#!/usr/bin/env python3
"""The accuracy report (docs/benchmarks.md): from bench/run.sh's runs folder, writes
bench/reports/accuracy-<date>-<commit>.md and .json and its plots in bench/reports/accuracy-<date>-<commit>/:
per-frame error curves, weight curves (truth, solved, peer) of the most active shapes, a contact sheet of the
review overlays and a heat-map of the face-vertex error; with the comparison to the previous committed report.

    accuracy_report.py --runs DIR --cases DIR --commit C --reports bench/reports --batch facelab_batch CASE...
"""
import argparse
import datetime
import json
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "gt"))
from rig_mesh import read_topology  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# (key, heading, digits, better): better is "low", "high", or "truth" (closer to the truth's own figure).
METRICS = [
    ("coverage", "coverage (frames ok)", 2, "high"),
    ("vertex_mm", "face-vertex error, mean (mm)", 2, "low"),
    ("vertex_p95_mm", "face-vertex error, 95th pct (mm)", 2, "low"),
    ("aligned_mm", "after similarity alignment, mean (mm)", 2, "low"),
    ("aligned_p95_mm", "after similarity alignment, 95th pct (mm)", 2, "low"),
    ("reprojection_px", "reprojection of face vertices (px)", 2, "low"),
    ("landmark_px", "68 landmarks (px)", 2, "low"),
    ("rotation_deg", "rotation (deg)", 2, "low"),
    ("translation_mm", "translation (mm)", 1, "low"),
    ("weight_mae", "expression weight MAE", 3, "low"),
    ("active", "active weights (> 0.05), mean", 1, "truth:active_truth"),
    ("jitter_mm", "jitter (mm/frame², 2nd difference)", 3, "truth:jitter_truth_mm"),
]
TARGETS = {  # issue 12's goals for the solve, per case (docs/benchmarks.md)
    "frontal": {"vertex_mm": 1.0, "reprojection_px": 0.3, "weight_mae": 0.03},
    "profile": {"vertex_mm": 2.0},
    "distant": {"vertex_mm": 2.0},
}
ORDER = ["facelab", "init", "peer"]


def fmt(x, digits):
    return "–" if x is None else f"{x:.{digits}f}"


def machine(batch):
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    try:
        devices = subprocess.run([batch, "devices"], capture_output=True, text=True, timeout=60).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        devices = "?"
    chosen = next((l.strip() for l in devices.splitlines() if "*" in l), devices.splitlines()[0] if devices else "?")
    import os
    return {"cpu": cpu, "cores": os.cpu_count(), "os": platform.platform(), "device": chosen}


def load_solution_weights(path, actor):
    sol = json.loads(Path(path).read_text())
    a = next(x for x in sol["actors"] if x["name"] == actor)
    return a["expressions"], {f["frame"]: f["weights"] for f in a["frames"] if f["status"] == "ok"}


def plot_errors(case, score, out):
    actors = score["scores"][0]["actors"]
    fig, axes = plt.subplots(1, len(actors), figsize=(5.2 * len(actors), 2.8), squeeze=False)
    for ai, actor in enumerate(actors):
        ax = axes[0][ai]
        for s in score["scores"]:
            if s["label"].startswith("floor"):
                continue
            fr = s["actors"][ai]["frames"]
            ax.plot([f["frame"] for f in fr], [f["vertex_mm"] for f in fr], label=s["label"], marker=".")
        ax.set_title(f"{case}: {actor['actor']}", fontsize=9)
        ax.set_xlabel("frame", fontsize=8)
        ax.set_ylabel("face-vertex error (mm)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=72)
    plt.close(fig)


def plot_weights(case, case_dir, run_dir, solutions, out):
    gt = json.loads((case_dir / "gt.json").read_text())
    actor = gt["actors"][0]
    names = actor["expressions"]
    w = np.array([f["weights"] for f in actor["frames"]])
    frames = [f["frame"] for f in actor["frames"]]
    top = list(np.argsort(-w.max(axis=0))[:4])
    fig, axes = plt.subplots(1, 4, figsize=(13, 2.6))
    for ax, k in zip(axes, top):
        ax.plot(frames, w[:, k], "k-", lw=2, label="truth")
        for label, path in solutions.items():
            exprs, by_frame = load_solution_weights(path, actor["name"])
            if names[k] not in exprs:
                continue
            j = exprs.index(names[k])
            xs = [f for f in frames if f in by_frame]
            ax.plot(xs, [by_frame[f][j] for f in xs], marker=".", label=label)
        ax.set_title(f"{case}: {names[k]}", fontsize=9)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=72)
    plt.close(fig)


def contact_sheet(cases, runs, cases_dir, out):
    import cv2
    tiles = []
    for case in cases:
        review = runs / case / "review"
        shots = sorted(review.glob("*.shaded.*.jpg"))
        if not shots:
            continue
        actor = shots[0].name.split(".shaded.")[0]
        shots = [s for s in shots if s.name.startswith(actor + ".")]
        picks = [shots[int(i)] for i in np.linspace(0, len(shots) - 1, 4)]
        box = json.loads((cases_dir / case / "shot.json").read_text())["actors"][0]["hint"]["box"]
        row = []
        for p in picks:
            img = cv2.imread(str(p))
            # Around the first actor's hint box, 1.8x its size: the faces, not the plate.
            cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
            half = 0.9 * max(box[2] - box[0], box[3] - box[1])
            x0, y0 = max(0, int(cx - half)), max(0, int(cy - half))
            img = img[y0:int(cy + half), x0:int(cx + half)]
            scale = 200 / img.shape[0]
            img = cv2.resize(img, (int(img.shape[1] * scale), 200), interpolation=cv2.INTER_AREA)
            for colour, thick in (((0, 0, 0), 3), ((255, 255, 255), 1)):
                cv2.putText(img, f"{case} {p.name.split('.')[-2]}", (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                            colour, thick, cv2.LINE_AA)
            row.append(img)
        tiles.append(np.hstack(row))
    if not tiles:
        return False
    width = max(t.shape[1] for t in tiles)
    tiles = [np.pad(t, ((0, 0), (0, width - t.shape[1]), (0, 0))) for t in tiles]
    cv2.imwrite(str(out), np.vstack(tiles), [cv2.IMWRITE_JPEG_QUALITY, 80])
    return True


def heat_map(scores_by_case, rig_json, cache, out):
    """The mean face-vertex error of the best method per case on the rig's neutral face (frontal view): in
    camera space (top row) and after the per-frame similarity alignment (bottom row)."""
    rig = json.loads(Path(rig_json).read_text())
    neutral = np.array([[float(x) for x in l.split()[1:4]] for l in open(Path(rig_json).parent / rig["neutral"])
                        if l.startswith("v ")])
    last = rig["regions"]["face"]["vertices"][1]
    tris = read_topology(rig_json, cache)["M_Face"]
    tris = tris[(tris <= last).all(axis=1)]
    n = len(scores_by_case)
    fig, axes = plt.subplots(2, n, figsize=(2.8 * n, 6.2), squeeze=False)
    for col, (case, (label, camera_space, aligned)) in enumerate(scores_by_case.items()):
        for row, (errors, what) in enumerate(((camera_space, "camera space"), (aligned, "aligned"))):
            ax = axes[row][col]
            e = np.nan_to_num(np.array([np.nan if x is None else x for x in errors], dtype=float), nan=0.0)
            tpc = ax.tripcolor(neutral[: last + 1, 0], neutral[: last + 1, 1], tris, e[: last + 1],
                               shading="gouraud", cmap="inferno", vmin=0, vmax=max(1.0, np.percentile(e, 98)))
            ax.set_aspect("equal")
            ax.axis("off")
            ax.set_title(f"{case}: {label}, {what}", fontsize=7)
            cb = fig.colorbar(tpc, ax=ax, fraction=0.046, pad=0.02)
            cb.set_label("mm", fontsize=7)
            cb.ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(out, dpi=72)
    plt.close(fig)


def report_order(path):
    """Reports sort by date, then by their commit's time in git (hashes sort at random), then by file time."""
    report = json.loads(path.read_text())
    commit = report.get("commit", "").split("+")[0]
    shown = subprocess.run(["git", "show", "-s", "--format=%ct", commit], capture_output=True, text=True)
    commit_time = int(shown.stdout.strip()) if shown.returncode == 0 and shown.stdout.strip() else 0
    return report.get("date", ""), commit_time, path.stat().st_mtime


def compare(current, previous):
    """better / worse / same per case, method, actor and metric against the previous report."""
    lines = []
    for case, c in current["cases"].items():
        p = previous["cases"].get(case)
        if not p:
            continue
        for method, actors in c["methods"].items():
            pm = p["methods"].get(method)
            if not pm:
                continue
            for actor, m in actors.items():
                pa = pm.get(actor)
                if not pa:
                    continue
                verdicts = []
                for key, _, digits, better in METRICS:
                    now, before = m.get(key), pa.get(key)
                    if now is None or before is None:
                        continue
                    # Compared as shown: a change below the table's last digit is no change.
                    a, b = round(now, digits), round(before, digits)
                    if better.startswith("truth:"):
                        ref_key = better.split(":")[1]
                        if m.get(ref_key) is None or pa.get(ref_key) is None:
                            continue
                        a, b = abs(a - round(m[ref_key], digits)), abs(b - round(pa[ref_key], digits))
                    if a == b:
                        continue
                    good = (a > b) if better == "high" else (a < b)
                    verdicts.append(f"{key} {'better' if good else 'worse'} ({fmt(before, digits)} → {fmt(now, digits)})")
                lines.append(f"- {case} / {method} / {actor}: " + ("; ".join(verdicts) if verdicts else "unchanged"))
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=Path, required=True)
    ap.add_argument("--cases", type=Path, required=True)
    ap.add_argument("--commit", required=True)
    ap.add_argument("--reports", type=Path, required=True)
    ap.add_argument("--batch", required=True)
    ap.add_argument("names", nargs="+")
    args = ap.parse_args()

    date = datetime.date.today().isoformat()
    stem = f"accuracy-{date}-{args.commit}"
    plots = args.reports / stem
    plots.mkdir(parents=True, exist_ok=True)
    report = {"format": "facelab.accuracy_report/1", "date": date, "commit": args.commit,
              "machine": machine(args.batch), "cases": {}}
    md_cases, heat = [], {}
    rig_json = None
    for case in args.names:
        run_dir, case_dir = args.runs / case, args.cases / case
        score = json.loads((run_dir / "score.json").read_text())
        meta = json.loads((case_dir / "generated.json").read_text())
        rig_json = score["rig"]
        methods = {}
        for s in score["scores"]:
            methods[s["label"]] = {a["actor"]: {k: v for k, v in a.items()
                                                if k not in ("frames", "vertex_error_mm", "aligned_error_mm")}
                                   for a in s["actors"]}
            for a in methods[s["label"]].values():
                a["seconds_per_frame"] = s["seconds_per_frame"]
        report["cases"][case] = {"frames": len(meta["frames"]), "face_height_px": meta["face_height_px"],
                                 "convention_check": meta["convention_check"],
                                 "render_s_per_frame": meta["render_s_per_frame"], "spec": meta["case"],
                                 "methods": methods}
        labels = [l for l in ORDER if l in methods] + [l for l in methods if l not in ORDER]
        def solution_file(label):
            if label == "facelab":
                return run_dir / "solve/solution.json"
            if label.startswith("facelab-"):  # a stage ablation: solve-<what>/
                return run_dir / f"solve-{label[len('facelab-'):]}/solution.json"
            return run_dir / ("landmarks/init.json" if label == "init" else "peer.json")
        solutions = {l: solution_file(l) for l in labels if not l.startswith("floor") and "-no_" not in l}
        plot_errors(case, score, plots / f"errors-{case}.png")
        plot_weights(case, case_dir, run_dir, solutions, plots / f"weights-{case}.png")
        best = next(s for s in score["scores"] if s["label"] == labels[0])
        heat[case] = (best["label"], best["actors"][0]["vertex_error_mm"], best["actors"][0]["aligned_error_mm"])

        spec = meta["case"]
        lines = [f"### {case}",
                 "",
                 f"{len(meta['frames'])} frames, {spec['size'][0]}×{spec['size'][1]}, face (brows to chin) "
                 f"{', '.join(f'{h:.0f}' for h in meta['face_height_px'])} px, yaw {spec['yaw']}±{spec['yaw_range']}°, "
                 f"{'key light with shadows, ' if spec['key_light'] else ''}{'textured wall, ' if spec['background'] else ''}"
                 f"{'defocus, ' if spec['aperture_cm'] else ''}{'noise σ=' + str(spec['noise']) + ', ' if spec['noise'] else ''}"
                 f"{spec['spp']} spp; camera-convention check: {meta['convention_check']['landmarks_checked']} landmark "
                 f"vertices within {meta['convention_check']['max_px']:.3f} px.", ""]
        for actor in methods[labels[0]]:
            truth = methods[labels[0]][actor]
            lines.append(f"**{actor}** (truth: {truth['active_truth']:.1f} active weights, jitter "
                         f"{truth['jitter_truth_mm']:.3f} mm/frame²)" if truth.get("jitter_truth_mm") is not None
                         else f"**{actor}**")
            lines.append("")
            lines.append("| metric | " + " | ".join(labels) + " | target |")
            lines.append("| --- | " + " | ".join("---:" for _ in labels) + " | ---: |")
            for key, heading, digits, _ in METRICS + [("seconds_per_frame", "s/frame", 2, "low")]:
                target = TARGETS.get(case, {}).get(key)
                row = [fmt(methods[l][actor].get(key), digits) for l in labels]
                lines.append(f"| {heading} | " + " | ".join(row) + f" | {'≤ ' + str(target) if target else ''} |")
            lines.append("")
        lines += [f"![per-frame error]({stem}/errors-{case}.png)", "", f"![weights]({stem}/weights-{case}.png)", ""]
        md_cases.append("\n".join(lines))

    heat_map(heat, rig_json, args.cases / ".work", plots / "heat-map.png")
    sheet = contact_sheet(args.names, args.runs, args.cases, plots / "contact-sheet.jpg")

    previous = sorted((p for p in args.reports.glob("accuracy-*.json") if p.stem != stem), key=report_order)
    comparison = compare(report, json.loads(previous[-1].read_text())) if previous else []
    report["previous"] = previous[-1].name if previous else None
    (args.reports / f"{stem}.json").write_text(json.dumps(report, indent=2) + "\n")

    m = report["machine"]
    md = [f"# Accuracy benchmark, {date}, commit {args.commit}", "",
          "Path-traced ground truth (bench/gt/, Mitsuba), scored by bench/score (docs/benchmarks.md says what "
          "each metric and floor means). Columns: `facelab` the full solve (when it exists), `init` FaceLab's "
          "landmark init alone (`landmarks --init`), `peer` MediaPipe's blendshapes + canonical-mesh PnP, "
          "then the floors computed from the truth.", "",
          f"Machine: {m['cpu']}, {m['cores']} cores, {m['os']}; OpenCL device: {m['device']}.", ""]
    if "facelab" not in report["cases"][args.names[0]]["methods"]:
        md += ["`facelab_batch solve` is not in this build: the solve's column and its stage ablations "
               "(landmark init only; full solve without sparsity; without the temporal term; without Embree "
               "visibility) are left for the run after it lands. The `init` column is the first ablation.", ""]
    else:
        md += ["Stage ablations: `init` is the landmark init alone; on frontal and profile, `facelab-no_sparsity` "
               "and `facelab-no_temporal` are the same solve with that term dropped (the shot's "
               "`solve.terms.<term>` set to null); `facelab-known` is the same actor solved as a known one (its "
               "truth's identity of every mode and albedo given, with a landmark init of its own). The ablation "
               "without Embree visibility (back-face culling instead) needs a solve switch that does not exist "
               "yet.", ""]
    md += md_cases
    md += ["## Error on the face", "", f"![heat-map]({stem}/heat-map.png)", ""]
    if sheet:
        md += ["## Overlays", "", f"![contact sheet]({stem}/contact-sheet.jpg)", ""]
    md += ["## Against the previous report", ""]
    md += (comparison if comparison else [f"No earlier accuracy report in {args.reports} to compare with."
                                          if not previous else f"Nothing comparable in {previous[-1].name}."])
    (args.reports / f"{stem}.md").write_text("\n".join(md) + "\n")
    print(f"report written to {args.reports / (stem + '.md')}")


if __name__ == "__main__":
    sys.exit(main())
