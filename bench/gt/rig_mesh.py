"""The rig's triangulated topology read from its neutral OBJ, for the ground-truth renders and the peer.
Positions never come from here: bench_gt_mesh evaluates the rig with the engine's own twin."""
import json
from pathlib import Path

import numpy as np


def read_topology(rig_json, cache):
    """Triangles per OBJ material group (usemtl) and `all` of them in the rig's triangle numbering: quads
    (a, b, c, d) split into (a, b, c), (a, c, d), face by face (DESIGN.md §5, §8). Cached as .npz under
    `cache`, keyed by the OBJ's size and modification time."""
    rig = json.loads(Path(rig_json).read_text())
    obj = Path(rig_json).parent / rig["neutral"]
    key = f"{obj.stat().st_size}-{int(obj.stat().st_mtime)}"
    cached = Path(cache) / f"topology-{key}.npz"
    if cached.exists():
        data = np.load(cached)
        return {name: data[name] for name in data.files}
    groups, every, current = {}, [], None
    with open(obj) as f:
        for line in f:
            if line.startswith("usemtl"):
                current = line.split()[1]
            elif line.startswith("f "):
                ids = [int(p.split("/")[0]) - 1 for p in line.split()[1:]]
                tris = [(ids[0], ids[1], ids[2])] + ([(ids[0], ids[2], ids[3])] if len(ids) == 4 else [])
                groups.setdefault(current, []).extend(tris)
                every.extend(tris)
    out = {name: np.asarray(t, dtype=np.int32) for name, t in groups.items()}
    out["all"] = np.asarray(every, dtype=np.int32)
    Path(cache).mkdir(parents=True, exist_ok=True)
    np.savez(cached, **out)
    return out
