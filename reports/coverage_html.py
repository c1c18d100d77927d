"""Merge coverage databases of several runs and write the HTML coverage report.

    python -m sampler_uvm.reports.coverage_html OUT_DIR run1/coverage.yml run2/coverage.yml ...

The report is one self-contained HTML file: every cover point's bins with hits and goal, and
each cross as a heat map.
"""

from __future__ import annotations

import argparse
import ast
import html
import sys
from pathlib import Path

import yaml
from cocotb_coverage.coverage import merge_coverage

from sampler_uvm.coverage.goals import GOALS, goal_of, unmet_goals

CROSSES = {"sampler.cross.u1_alpha": ("u1", "alpha"), "sampler.cross.u1_view": ("u1", "view")}


def merge(files: list[str], merged: Path) -> dict:
    """Sum the hits of the given YAML databases into merged and return it."""
    if not files:
        raise ValueError("no coverage databases to merge")
    merged.parent.mkdir(parents=True, exist_ok=True)
    if len(files) == 1:
        merged.write_text(Path(files[0]).read_text())
    else:
        merge_coverage(lambda *_: None, str(merged), *files)
    return yaml.safe_load(merged.read_text())


def unmet(database: dict) -> list[str]:
    return unmet_goals(database)


def _cell(hits: int, goal: int, peak: int) -> str:
    if hits < goal:
        colour = "#f4b6b6"
    else:
        shade = int(235 - 140 * min(hits / max(peak, 1), 1.0))
        colour = f"rgb({shade},{min(shade + 20, 255)},255)"
    return f'<td style="background:{colour}" title="goal {goal}">{hits}</td>'


def _point_table(name: str, bins: dict) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(str(label))}</td>{_cell(hits, goal_of(name, str(label)), 0)}"
        f"<td>{goal_of(name, str(label))}</td>"
        f"<td>{'met' if hits >= goal_of(name, str(label)) else 'MISSED'}</td></tr>"
        for label, hits in bins.items())
    return (f"<h3>{html.escape(name)}</h3><table><tr><th>bin</th><th>hits</th><th>goal</th>"
            f"<th>status</th></tr>{rows}</table>")


def _cross_heat_map(name: str, bins: dict) -> str:
    cells = {ast.literal_eval(key): hits for key, hits in bins.items()}
    rows = list(dict.fromkeys(k[0] for k in cells))
    columns = list(dict.fromkeys(k[1] for k in cells))
    peak = max(cells.values(), default=0)
    goal = GOALS.get(name, 0)
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = "".join(
        f"<tr><th>{html.escape(str(r))}</th>"
        + "".join(_cell(cells.get((r, c), 0), goal, peak) for c in columns) + "</tr>"
        for r in rows)
    axes = CROSSES.get(name, ("", ""))
    return (f"<h3>{html.escape(name)} (rows {axes[0]}, columns {axes[1]}; goal {goal} per "
            f"cell)</h3><table><tr><th></th>{head}</tr>{body}</table>")


def write_html(database: dict, path: Path) -> Path:
    missing = unmet_goals(database)
    sections = []
    for name in sorted(database):
        entry = database[name]
        if not isinstance(entry, dict) or "bins:_hits" not in entry:
            continue
        if name in CROSSES:
            sections.append(_cross_heat_map(name, entry["bins:_hits"]))
        else:
            sections.append(_point_table(name, entry["bins:_hits"]))
    status = ("all coverage goals met" if not missing else
              f"{len(missing)} bins below goal: " + ", ".join(html.escape(m) for m in missing))
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>sampler-uvm coverage</title>
<style>body {{ font-family: sans-serif; margin: 2em; }} table {{ border-collapse: collapse;
margin-bottom: 1.5em; }} td, th {{ border: 1px solid #999; padding: 2px 6px; font-size: 12px;
text-align: right; }}</style></head><body>
<h1>Functional coverage</h1><p>{status}</p>{''.join(sections)}</body></html>
"""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("files", nargs="+")
    args = parser.parse_args()
    database = merge(args.files, args.out_dir / "merged.yml")
    page = write_html(database, args.out_dir / "index.html")
    missing = unmet(database)
    print(f"merged {len(args.files)} databases; report {page}")
    for line in missing:
        print(f"  below goal: {line}")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
