"""The generated tables of README.md and docs/, from ``results/`` and the schema.

``python -m rcmskill.summarize --readme`` renders them. Blocks, each between
``<!-- NAME:start -->`` and ``<!-- NAME:end -->`` (:data:`DOCUMENTS` says where):

- ``claims``: every claim of every notebook, the paper profile's seed 0 (``metrics.json``)
  beside the statistics over the unseen seeds (``seeds/summary.json``, made by
  ``python -m rcmskill.summarize``);
- ``measured``: the measurements the documents discuss, likewise;
- ``bench``: ``bench.json`` (``python -m rcmskill.bench --json results/bench.json``);
- ``timings``: the wall times of the committed run (``provenance.json``, ``timings.json``);
- ``keys``: every key of the config with its default and meaning (:mod:`.keys`).

Nothing in these tables is typed by hand; a test fails when a document is stale.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

__all__ = ["DOCUMENTS", "blocks", "measured_rows"]

#: Which blocks each document holds (paths relative to the checkout).
DOCUMENTS = {
    "README.md": ("claims",),
    "docs/results.md": ("measured",),
    "docs/benchmark.md": ("bench", "timings"),
    "docs/keys.md": ("keys",),
}


def measured_rows(block: str) -> list[tuple[str, str, str]]:
    """(notebook, what, metric) of every row of a rendered ``measured`` table: the document
    holds its own captions, the numbers are filled in from the results."""
    out = []
    for line in block.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[2].startswith("`"):
            out.append((cells[0], cells[1], cells[2].strip("`")))
    return out


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    if isinstance(x, int) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e5):
        return f"{int(x)}"
    a = abs(x)
    if a >= 1e5 or a < 1e-3:
        return f"{x:.2e}"
    return f"{x:.3g}"


def _stats(rows: dict, notebook: str, metric: str) -> str:
    r = rows.get((notebook, metric))
    if r is None:
        return "-"
    worst = r["worst"]
    worst = "no value" if isinstance(worst, float) and math.isnan(worst) else _fmt(worst)
    text = f"{_fmt(r['median'])}, worst {worst} ({r['worst_seed']})"
    if "n_missed" in r:
        text += f"; missed {r['n_missed']}/{r['n']}"
    return text


def blocks(results: Path, measured: list[tuple[str, str, str]] = ()) -> dict[str, str]:
    """Every generated block's Markdown, by name; ``measured`` the rows of that table
    (:func:`measured_rows` of the document's current one)."""
    results = Path(results)
    metrics = json.loads((results / "metrics.json").read_text())
    summary_path = results / "seeds" / "summary.json"
    summary = (
        json.loads(summary_path.read_text()) if summary_path.exists() else {"rows": [], "seeds": []}
    )
    rows = {(r["notebook"], r["metric"]): r for r in summary["rows"]}
    seeds = summary["seeds"]
    span = f"seeds {min(seeds)}-{max(seeds)}" if seeds else "no seed sweep yet"
    out = {}
    lines = [
        f"| notebook | claim (paper) | metric | needs | seed 0 | over {len(seeds)} unseen seeds "
        f"({span}): median, worst (seed) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for notebook, entry in metrics.items():
        for c in (entry.get("claims") or {}).values():
            mark = "" if c["passed"] else " **MISSED**"
            lines.append(
                f"| {notebook} | {c['text']} | `{c['metric']}` | {c['op']} "
                f"{_fmt(c['threshold'])} | {_fmt(c['value'])}{mark} | "
                f"{_stats(rows, notebook, c['metric'])} |"
            )
    out["claims"] = "\n".join(lines)
    lines = [
        f"| notebook | measured | metric | seed 0 | over {len(seeds)} unseen seeds: "
        "median, worst (seed) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for notebook, what, metric in measured:
        if notebook in metrics and metric in metrics[notebook]:
            lines.append(
                f"| {notebook} | {what} | `{metric}` | {_fmt(metrics[notebook][metric])} | "
                f"{_stats(rows, notebook, metric)} |"
            )
    out["measured"] = "\n".join(lines)
    bench = results / "bench.json"
    lines = [
        "| row | what | ours (ms) | peer | peer (ms) | peer / ours | target |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    if bench.exists():
        for r in json.loads(bench.read_text()):
            peer = "" if r["peer_s"] is None else f"{1e3 * r['peer_s']:.4g}"
            ratio = "" if r["peer_s"] is None else f"{r['peer_s'] / r['ours_s']:.3g}"
            target = ""
            if r.get("target"):
                target = f"{r['target']}: " + ("met" if r["met"] else "**MISSED**")
            lines.append(
                f"| `{r['name']}` | {r['what']} | {1e3 * r['ours_s']:.4g} | "
                f"{r['peer'] or '-'} | {peer} | {ratio} | {target} |"
            )
    out["bench"] = "\n".join(lines)
    timings = (
        json.loads((results / "timings.json").read_text())
        if (results / "timings.json").exists()
        else {}
    )
    prov = (
        json.loads((results / "provenance.json").read_text())
        if (results / "provenance.json").exists()
        else {}
    )
    lines = ["| notebook | wall time in the committed run (s) |", "| --- | --- |"]
    for name, entry in (prov.get("notebooks") or {}).items():
        lines.append(f"| {name} | {_fmt(entry.get('wall_s'))} |")
    for name, entry in timings.items():
        for k, v in entry.items():
            lines.append(f"| {name}: `{k}` | {_fmt(v)} |")
    out["timings"] = "\n".join(lines)
    from .keys import table

    out["keys"] = table()
    return out
