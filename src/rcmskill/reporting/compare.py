"""Two results folders side by side: how far every saved array and metric is apart.

``python -m rcmskill.compare A B [--rtol 1e-9]`` reads ``data/*.npz`` and ``metrics.json`` of
both folders (two runs of one config on two machines, or of two versions of the code) and prints,
per array and per metric, the largest difference relative to the largest magnitude of ``A``'s
values; it exits 1 when anything differs by more than ``rtol``, or is in one folder only.
Timings and provenance are not compared: they differ from run to run by design.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

__all__ = ["compare", "main"]


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    """``max |a - b| / max |a|`` over the finite entries (0 for equal arrays; NaNs must sit
    at the same places, and non-numeric arrays must be equal, else inf)."""
    if a.shape != b.shape:
        return math.inf
    if a.dtype.kind not in "fciub" or b.dtype.kind not in "fciub":
        return 0.0 if np.array_equal(a, b) else math.inf
    a, b = a.astype(float), b.astype(float)
    if not np.array_equal(np.isnan(a), np.isnan(b)):
        return math.inf
    finite = np.isfinite(a) & np.isfinite(b)
    if not np.array_equal(a[~finite & ~np.isnan(a)], b[~finite & ~np.isnan(b)]):
        return math.inf  # infinities at different places or of different signs
    if not finite.any():
        return 0.0
    diff = float(np.max(np.abs(a[finite] - b[finite])))
    scale = float(np.max(np.abs(a[finite])))
    return diff / scale if scale > 0 else (0.0 if diff == 0 else math.inf)


def _leaves(value, prefix: str = ""):
    """The numbers (and other leaves) of a metrics entry, by dotted key."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        yield prefix, np.asarray(value, dtype=float)
    else:
        yield prefix, value


def compare(a: str | Path, b: str | Path) -> dict[str, float]:
    """The relative difference of every array and metric of results folders ``a`` and ``b``.

    Returns
    -------
    dict of str to float
        ``data/<name>.npz:<array>`` and ``metrics:<notebook>.<key>`` to the largest difference
        relative to the largest magnitude in ``a`` (0: equal; inf: in one folder only, of
        another shape, or a non-numeric value that differs).

    Raises
    ------
    FileNotFoundError
        If a folder has neither ``data/`` nor ``metrics.json`` (named).
    """
    a, b = Path(a), Path(b)
    for folder in (a, b):
        if not (folder / "data").is_dir() and not (folder / "metrics.json").exists():
            raise FileNotFoundError(f"{folder} is not a results folder (no data/, no metrics.json)")
    out: dict[str, float] = {}
    names = sorted(
        {p.name for p in (a / "data").glob("*.npz")} | {p.name for p in (b / "data").glob("*.npz")}
    )
    for name in names:
        pa, pb = a / "data" / name, b / "data" / name
        if not (pa.exists() and pb.exists()):
            out[f"data/{name}"] = math.inf
            continue
        with np.load(pa) as za, np.load(pb) as zb:
            for key in sorted(set(za.files) | set(zb.files)):
                label = f"data/{name}:{key}"
                if key not in za.files or key not in zb.files:
                    out[label] = math.inf
                else:
                    out[label] = _relative(za[key], zb[key])
    ma, mb = ({}, {})
    if (a / "metrics.json").exists():
        ma = dict(_leaves(json.loads((a / "metrics.json").read_text())))
    if (b / "metrics.json").exists():
        mb = dict(_leaves(json.loads((b / "metrics.json").read_text())))
    for key in sorted(set(ma) | set(mb)):
        label = f"metrics:{key}"
        if key not in ma or key not in mb:
            out[label] = math.inf
            continue
        va, vb = ma[key], mb[key]
        numeric = (int, float, np.ndarray)
        if isinstance(va, numeric) and isinstance(vb, numeric) and not isinstance(va, bool):
            out[label] = _relative(np.atleast_1d(np.asarray(va, float)),
                                   np.atleast_1d(np.asarray(vb, float)))  # fmt: skip
        else:
            out[label] = 0.0 if va == vb else math.inf
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rcmskill.compare", description=__doc__)
    parser.add_argument("a", help="a results folder (the reference)")
    parser.add_argument("b", help="another results folder")
    parser.add_argument("--rtol", type=float, default=1e-9, help="allowed relative difference")
    parser.add_argument("--all", action="store_true", help="print equal entries too")
    args = parser.parse_args(argv)
    try:
        diffs = compare(args.a, args.b)
    except FileNotFoundError as e:
        print(f"rcmskill.compare: {e}")
        return 2
    over = {k: v for k, v in diffs.items() if v > args.rtol}
    for key, value in diffs.items():
        if args.all or value > args.rtol:
            print(f"{'DIFFERS' if value > args.rtol else 'equal  '} {value:10.3g}  {key}")
    print(
        f"{len(diffs)} arrays and metrics compared: {len(diffs) - len(over)} within "
        f"rtol={args.rtol:g}, {len(over)} beyond"
    )
    return 1 if over else 0
