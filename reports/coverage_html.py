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

from sampler_uvm.coverage.database import merge
from sampler_uvm.coverage.goals import goal_of, unmet_goals
from sampler_uvm.coverage.sampler_coverage import ALL_CROSSES, POINT_BINS


def in_bin_order(name: str, bins: dict) -> dict:
    """A cover point's bins in the order its definition lists them (the YAML database sorts
    them as strings: [0/16, [1/16, [10/16, ...); a cross's cells in its points' orders."""
    if name in ALL_CROSSES:
        first, second = (POINT_BINS[item] for item in ALL_CROSSES[name])
        rank = {str((a, b)): i for i, (a, b) in
                enumerate((a, b) for a in first for b in second)}
    else:
        rank = {label: i for i, label in enumerate(POINT_BINS.get(name, []))}
    return dict(sorted(bins.items(), key=lambda item: (rank.get(str(item[0]), len(rank)),
                                                        str(item[0]))))


def _cell(hits: int, goal: int, peak: int) -> str:
    if hits < goal:
        colour = "#f4b6b6"
    else:
        shade = int(235 - 140 * min(hits / max(peak, 1), 1.0))
        colour = f"rgb({shade},{min(shade + 20, 255)},255)"
    return f'<td style="background:{colour}" title="goal {goal}">{hits}</td>'


def _point_table(name: str, bins: dict) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(str(label))}</td>{_cell(hits, goal_of(name), 0)}"
        f"<td>{goal_of(name)}</td>"
        f"<td>{'met' if hits >= goal_of(name) else 'MISSED'}</td></tr>"
        for label, hits in bins.items())
    return (f"<h3>{html.escape(name)}</h3><table><tr><th>bin</th><th>hits</th><th>goal</th>"
            f"<th>status</th></tr>{rows}</table>")


def _cross_heat_map(name: str, bins: dict) -> str:
    cells = {ast.literal_eval(key): hits for key, hits in bins.items()}
    rows = list(dict.fromkeys(k[0] for k in cells))
    columns = list(dict.fromkeys(k[1] for k in cells))
    peak = max(cells.values(), default=0)
    goal = goal_of(name)
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = "".join(
        f"<tr><th>{html.escape(str(r))}</th>"
        + "".join(_cell(cells.get((r, c), 0), goal, peak) for c in columns) + "</tr>"
        for r in rows)
    axes = [item.split(".", 1)[1] for item in ALL_CROSSES[name]]
    return (f"<h3>{html.escape(name)} (rows {axes[0]}, columns {axes[1]}; goal {goal} per "
            f"cell)</h3><table><tr><th></th>{head}</tr>{body}</table>")


def coverage_html(database: dict) -> str:
    """The status line and every cover point's table and cross's heat map, bins in order."""
    missing = unmet_goals(database)
    sections = []
    for name in sorted(database):
        entry = database[name]
        if not isinstance(entry, dict) or "bins:_hits" not in entry:
            continue
        bins = in_bin_order(name, entry["bins:_hits"])
        if name in ALL_CROSSES:
            sections.append(_cross_heat_map(name, bins))
        else:
            sections.append(_point_table(name, bins))
    status = ("all coverage goals met" if not missing else
              f"{len(missing)} bins below goal: " + ", ".join(html.escape(m) for m in missing))
    return f"<p>{status}</p>{''.join(sections)}"


def write_html(database: dict, path: Path) -> Path:
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>sampler-uvm coverage</title>
<style>body {{ font-family: sans-serif; margin: 2em; }} table {{ border-collapse: collapse;
margin-bottom: 1.5em; }} td, th {{ border: 1px solid #999; padding: 2px 6px; font-size: 12px;
text-align: right; }}</style></head><body>
<h1>Functional coverage</h1>{coverage_html(database)}</body></html>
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
    missing = unmet_goals(database)
    print(f"merged {len(args.files)} databases; report {page}")
    for line in missing:
        print(f"  below goal: {line}")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
