"""Statistics over seeds, and the README's tables rendered from the results.

``python -m rcmskill.summarize DIR [--out OUT]`` reads every ``metrics.json`` under ``DIR`` (one
per job of a multirun, e.g. ``python -m rcmskill.run ... -m seed='range(100,116)'``) and writes
``summary.csv``, ``summary.md`` and ``summary.png`` into ``OUT`` (default ``DIR``): per metric the
median, the interquartile range and the worst seed, and per claim how many seeds miss it.

``python -m rcmskill.summarize --readme [--check]`` renders the generated blocks of README.md
and docs/ (the claims table, seed 0 beside the statistics over unseen seeds; the measurements;
the benchmark and the timings; the keys) from ``results/`` and the schema; ``--check`` only
reports whether any is stale (a test runs it).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

__all__ = ["collect", "main", "render_readme", "summarize"]

ROOT = Path(__file__).resolve().parents[3]


def collect(folder: str | Path) -> list[dict]:
    """Every ``metrics.json`` under ``folder`` (sorted by path), with its config's seed."""
    import yaml

    runs = []
    for path in sorted(Path(folder).rglob("metrics.json")):
        if "interactive" in path.parts:
            continue
        config = path.parent / "config.yaml"
        seed = yaml.safe_load(config.read_text()).get("seed") if config.exists() else None
        runs.append({"path": str(path), "seed": seed, "metrics": json.loads(path.read_text())})
    return runs


def _numbers(entry: dict) -> dict[str, float]:
    return {
        k: float(v)
        for k, v in entry.items()
        if isinstance(v, int | float) and not isinstance(v, bool) and k != "claims"
    }


def summarize(runs: list[dict]) -> list[dict]:
    """One row per notebook and metric over the runs.

    Returns
    -------
    list of dict
        ``notebook``, ``metric``, ``n``, ``median``, ``q25``, ``q75``, ``min``, ``max``,
        ``worst`` (the value farthest on the failing side for a claim's metric, else the max),
        ``worst_seed``; for a claim's metric also ``claim``, ``op``, ``threshold``, ``n_missed``.
    """
    rows = []
    notebooks = sorted({nb for r in runs for nb in r["metrics"]})
    for nb in notebooks:
        entries = [(r["seed"], r["metrics"][nb]) for r in runs if nb in r["metrics"]]
        claims = {}
        for _, e in entries:
            for name, c in (e.get("claims") or {}).items():
                claims.setdefault(c["metric"], (name, c["op"], c["threshold"]))
        metrics = sorted({k for _, e in entries for k in _numbers(e)} | set(claims))
        for metric in metrics:
            pairs = [(s, e.get(metric)) for s, e in entries]
            values = [
                (s, float(v)) for s, v in pairs if isinstance(v, int | float) and v is not None
            ]
            if not values:
                continue
            seeds, v = zip(*values, strict=True)
            v = np.asarray(v, dtype=float)
            row = {
                "notebook": nb,
                "metric": metric,
                "n": len(v),
                "median": float(np.median(v)),
                "q25": float(np.percentile(v, 25)),
                "q75": float(np.percentile(v, 75)),
                "min": float(v.min()),
                "max": float(v.max()),
            }
            worst = int(np.argmax(v))
            row["worst"], row["worst_seed"] = float(v[worst]), seeds[worst]
            if metric in claims:
                name, op, threshold = claims[metric]
                if op in (">=", ">"):
                    worst = int(np.argmin(v))
                elif op == "==":
                    worst = int(np.argmax(np.abs(v - float(threshold))))
                row["worst"], row["worst_seed"] = float(v[worst]), seeds[worst]
                passed = [
                    e["claims"][name]["passed"]
                    for _, e in entries
                    if name in (e.get("claims") or {})
                ]
                row.update(claim=name, op=op, threshold=threshold, n_missed=passed.count(False))
                row["n"] = len(passed)
                # a run that has no value misses the claim: it is the worst (a NaN, shown "-")
                lacking = [s for s, value in pairs if not isinstance(value, int | float)]
                if lacking:
                    row["worst"], row["worst_seed"] = math.nan, lacking[0]
            rows.append(row)
    return rows


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, int) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e6):
        return f"{int(x)}"
    return f"{x:.3g}"


def _markdown(rows: list[dict], runs: list[dict]) -> str:
    seeds = sorted(r["seed"] for r in runs if r["seed"] is not None)
    lines = [
        f"# Statistics over {len(runs)} runs (seeds {', '.join(map(str, seeds))})",
        "",
        "| notebook | metric | median | IQR | worst (seed) | claim | missed |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        claim = f"{r['op']} {_fmt(r['threshold'])}" if "claim" in r else ""
        missed = f"{r['n_missed']}/{r['n']}" if "claim" in r else ""
        lines.append(
            f"| {r['notebook']} | {r['metric']} | {_fmt(r['median'])} | "
            f"{_fmt(r['q25'])}-{_fmt(r['q75'])} | {_fmt(r['worst'])} ({r['worst_seed']}) | "
            f"{claim} | {missed} |"
        )
    return "\n".join(lines) + "\n"


def write(folder: str | Path, out: str | Path | None = None) -> list[dict]:
    """Summarise ``folder`` into ``out``: ``summary.csv``, ``summary.md``, ``summary.png``."""
    runs = collect(folder)
    if not runs:
        raise SystemExit(f"rcmskill.summarize: no metrics.json under {folder}")
    rows = summarize(runs)
    out = Path(folder if out is None else out)
    out.mkdir(parents=True, exist_ok=True)
    keys = [
        "notebook",
        "metric",
        "n",
        "median",
        "q25",
        "q75",
        "min",
        "max",
        "worst",
        "worst_seed",
        "claim",
        "op",
        "threshold",
        "n_missed",
    ]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    (out / "summary.csv").write_text(buf.getvalue())
    (out / "summary.md").write_text(_markdown(rows, runs))
    (out / "summary.json").write_text(
        json.dumps(
            {"seeds": sorted(r["seed"] for r in runs), "rows": rows}, indent=1, sort_keys=True
        )
        + "\n"
    )
    from ..figures import claims_over_seeds, save_figure
    from ..pipeline.provenance import code_version

    save_figure(claims_over_seeds(rows, runs), out / "summary.png", code_version())
    return rows


# -- the README ---------------------------------------------------------------------------------


def _block(text: str, name: str, body: str) -> str:
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    if start not in text or end not in text:
        raise SystemExit(f"rcmskill.summarize: README.md lacks the markers {start} ... {end}")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{start}\n{body.rstrip()}\n{end}{tail}"


def render_readme(readme: str, results: Path) -> str:
    """The README with its generated blocks rendered from ``results``."""
    return render(readme, "README.md", results)


def render(text: str, document: str, results: Path) -> str:
    """``text`` (of ``document``, a path relative to the checkout) with its blocks rendered."""
    from . import readme as tables

    current = re.search(r"<!-- measured:start -->\n(.*?)<!-- measured:end -->", text, re.S)
    rows = tables.measured_rows(current.group(1)) if current else []
    rendered = tables.blocks(results, rows)
    for name in tables.DOCUMENTS[document]:
        text = _block(text, name, rendered[name])
    return text


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m rcmskill.summarize",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("folder", nargs="?", help="a multirun folder (or any folder of runs)")
    parser.add_argument("--out", help="where to write the summary (default: the folder)")
    parser.add_argument(
        "--readme", action="store_true", help="render the tables of README.md and docs/"
    )
    parser.add_argument("--check", action="store_true", help="with --readme: fail if stale")
    parser.add_argument("--results", default=str(ROOT / "results"), help="the results to render")
    args = parser.parse_args(argv)
    if args.readme:
        from .readme import DOCUMENTS

        stale = []
        for document in DOCUMENTS:
            path = ROOT / document
            old = path.read_text()
            new = render(old, document, Path(args.results))
            if new != old:
                stale.append(document)
                if not args.check:
                    path.write_text(new)
        if args.check and stale:
            sys.exit(
                f"rcmskill.summarize: {', '.join(stale)} stale: "
                "run python -m rcmskill.summarize --readme"
            )
        return 0
    if not args.folder:
        parser.error("name a folder of runs, or --readme")
    rows = write(args.folder, args.out)
    missed = [r for r in rows if r.get("n_missed")]
    print(f"{len(rows)} metrics summarised into {args.out or args.folder}")
    for r in missed:
        worst = "no value" if math.isnan(r["worst"]) else f"{r['worst']:.4g}"
        print(
            f"MISSED on {r['n_missed']}/{r['n']} seeds: {r['notebook']}: {r['metric']} {r['op']} "
            f"{r['threshold']:g} (worst {worst}, seed {r['worst_seed']})"
        )
    return 0
