"""The solve's convergence tests' checks on a bench_score report (facelab.accuracy/1)."""
import json
import sys


class Report:
    def __init__(self, path):
        self.doc = json.load(open(path))
        self.failed = []

    def actor(self, label):
        """The figures of the first actor of solution `label`."""
        for s in self.doc["scores"]:
            if s["label"] == label:
                return s["actors"][0]
        raise SystemExit("no solution " + label)

    def improves(self, init, solve, keys):
        for key in keys:
            if not solve[key] < init[key]:
                self.fail(f"{key}: the solve ({solve[key]:.4g}) does not improve on the init ({init[key]:.4g})")

    def within(self, init, solve, bounds):
        for key, bound in bounds.items():
            print(f"{key}: init {init[key]:.4g}, solve {solve[key]:.4g} (bound {bound})")
            if not solve[key] <= bound:
                self.fail(f"{key}: {solve[key]:.4g} > {bound}")

    def fail(self, message):
        self.failed.append(message)

    def finish(self):
        if self.failed:
            print("\n".join(self.failed))
            sys.exit(1)
