"""SHA-256 of every preset's output arrays and metrics: the check that a
restructuring changed no number. Run from the repository root:

    python tools/fingerprint.py > before.json      # on the old tree
    python tools/fingerprint.py > after.json       # on the new one
    python tools/fingerprint.py --compare before.json after.json

Each preset runs at its own settings, truncated to ``--t-end`` seconds
(default 12 s: past the fault at 10 s, so the post-fault laws run too). The
hash of an array is over its float64 bytes; the metrics' over their JSON with
sorted keys and Python's repr of each float (which round-trips)."""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import warnings

import numpy as np


def _digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def fingerprint(t_end: float) -> dict[str, dict[str, str]]:
    import heli

    out: dict[str, dict[str, str]] = {}
    for name in heli.presets():
        s = heli.preset(name)
        s = s.with_({"simulation.t_end": min(t_end, s.simulation.t_end)})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = heli.simulate(s)
        row = {k: _digest(v) for k, v in r.arrays().items()}
        row["metrics"] = hashlib.sha256(json.dumps(r.metrics, sort_keys=True).encode()).hexdigest()
        out[name] = row
        print(name, file=sys.stderr)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--t-end", type=float, default=12.0)
    p.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    a = p.parse_args()
    if a.compare:
        before, after = (json.load(open(f)) for f in a.compare)
        bad = [(n, k) for n in before for k in before[n] if after.get(n, {}).get(k) != before[n][k]]
        missing = sorted(set(before) - set(after))
        for n, k in bad:
            print(f"differs: {n} {k}")
        print(f"{len(before)} presets, {sum(map(len, before.values()))} digests: "
              f"{len(bad)} differ, {len(missing)} presets missing")
        return 1 if bad or missing else 0
    json.dump(fingerprint(a.t_end), sys.stdout, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
