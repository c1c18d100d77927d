"""The report of profiled designs: <out>/index.html from the findings.json that
env/profile_run.py wrote, one self-contained page with the verdict first.

    python -m sampler_uvm.reports.profile_report build/paper_rtl

For each profile and simulator: its verdict, its findings per class, each finding with what was
measured, the stage and signal it localises to, the first failing request and the command that
reproduces it; the build patches applied to the design and the runs. Then the designs side by
side: every profile whose outputs answer to the same kind of reference in one table (latency,
share of isolated requests within the bound, angle error and bias against the float64 golden,
the chi-square's p and detectability N*, the pulled-back discrepancy, findings per class, and
the synthesis row where the profile names one). It computes nothing: it renders what the runs
recorded.
"""

from __future__ import annotations

import argparse
import html
import json
from pathlib import Path
from typing import Any

from sampler_uvm.dut.profile import load
from sampler_uvm.flow import toolchain
from sampler_uvm.flow.synth import PROFILE_TABLE_FILE
from sampler_uvm.scoreboards.profile_checks import DefectClass

COST_COLUMNS = ("xc7 DSP48E1", "xc7 LUT", "ECP5 MULT18X18D", "ECP5 Fmax MHz (seed 1)")


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict | list):
        return html.escape(json.dumps(value))
    return html.escape("" if value is None else str(value))


def _table(headers: list[str], rows: list[list[Any]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>"
                   for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _counts(verdict: dict) -> dict[DefectClass, int]:
    counts = dict.fromkeys(DefectClass, 0)
    for finding in verdict["findings"]:
        counts[DefectClass(finding["defect_class"])] += 1
    return counts


def _cost(row: dict | None, profile_file: str) -> list[Any]:
    """A profile's synthesis figures; none when its row is missing or was made from other
    sources, patches or parameters than the profile's now."""
    if row is None:
        return [f"not synthesised (nox -s synth -- --profiles {profile_file})"] + [""] * 3
    current = toolchain.profile_build_key(load(profile_file), "synthesis", False)
    if row["key"] != current:
        return [f"stale (nox -s synth -- --profiles {profile_file})"] + [""] * 3
    return [row["xc7"]["DSP48E1"], row["xc7"]["LUT"], row["ecp5"]["MULT18X18D"],
            row["fmax_mhz"] if row["fmax_mhz"] is not None
            else f"unrouted within {row['unrouted_within_s']:.0f} s" if "unrouted_within_s" in row
            else "not placed"]


def _bias(figures: dict) -> str | None:
    if "bias" not in figures:
        return None
    return f"{figures['bias']:+.2e} ± {figures['bias 99% half-width']:.1e}"


def side_by_side(verdicts: list[dict], synthesis: dict[str, dict]) -> list[list[Any]]:
    """One row per profile and simulator: the figures the reports of both designs share, and
    the synthesis row of measurements/synthesis_profiles.json where the profile has one."""
    rows = []
    for v in verdicts:
        figures = v["figures"]
        chi2 = figures.get("chi-square") or {}
        pulled_back = figures.get("pulled-back discrepancy") or {}
        counts = _counts(v)
        n_star = chi2.get("n_star", "")
        rows.append([v["profile"], v["simulator"], v["verdict"], figures.get("latency"),
                     figures.get("isolated within bound"), figures.get("angle vs golden median"),
                     figures.get("angle vs golden max"), _bias(figures), chi2.get("p_value"),
                     f"> {chi2['usable']}" if chi2 and n_star is None else n_star,
                     pulled_back.get("excess over ideal"), pulled_back.get("p_value"),
                     figures.get("formal"),
                     *counts.values(), *_cost(synthesis.get(v["profile"]), v["file"])])
    return rows


def render(verdicts: list[dict], synthesis: dict[str, dict]) -> str:
    failing = [v for v in verdicts if v["verdict"] != "PASS"]
    overall = "FAIL" if failing else "PASS"
    parts = [f"<h1>Profiled designs: {overall}</h1>",
             "<p>" + ", ".join(f"{html.escape(v['profile'])} [{v['simulator']}] "
                               f"<b>{v['verdict']}</b> ({len(v['findings'])} findings)"
                               for v in verdicts) + "</p>",
             "<h2>Side by side</h2>",
             _table(["profile", "simulator", "verdict", "latency", "isolated within bound",
                     "angle vs golden median (rad)", "angle vs golden max (rad)",
                     "bias (largest component, 99%)", "chi-square p", "chi-square N*",
                     "pulled-back T^2 excess over ideal", "pulled-back p (vs reference)",
                     "AXI-Stream rules, formally",
                     *(c.value for c in DefectClass), *COST_COLUMNS],
                    side_by_side(verdicts, synthesis))]
    for v in verdicts:
        parts.append(f"<h2>{html.escape(v['profile'])} [{v['simulator']}]: {v['verdict']}</h2>"
                     f"<p>profile {html.escape(v['file'])}, seed {v['seed']}</p>")
        if v["patches"]:
            parts.append("<h3>Build patches applied</h3>" + _table(
                ["patch", "reason"], [[p["file"], p["reason"]] for p in v["patches"]]))
        if v["findings"]:
            parts.append("<h3>Findings</h3>" + _table(
                ["class", "finding", "stage", "signal", "first request", "minimal request",
                 "reproduce"],
                [[f["defect_class"], f["summary"], f["stage"], f["signal"], f["first_request"],
                  f["minimal_request"], f["command"]] for f in v["findings"]]))
        coverage = v["figures"].get("u boundary coverage") or {}
        if coverage:
            labels = list(next(iter(coverage.values())))
            parts.append("<h3>u boundary bins of the isolated run: hits (failed)</h3>"
                         f"<p>cocotb-coverage database: coverage.xml and coverage.yml beside "
                         f"this page, under profiles.{html.escape(v['profile'])}."
                         f"{v['simulator']}</p>" + _table(
                ["u", *labels], [[role, *(bins[label] for label in labels)]
                                 for role, bins in coverage.items()]))
        parts.append("<h3>Runs</h3>" + _table(
            ["run", "requests", "responses", "cycles", "folder", "command"],
            [[r["run"], r["requests"], r["responses"], r["cycles"], r["folder"], r["command"]]
             for r in v["runs"]]))
    style = ("body{font-family:sans-serif;max-width:1400px;margin:auto}table{border-collapse:"
             "collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px;"
             "vertical-align:top}th{background:#eee}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>Profiled designs: "
            f"{overall}</title><style>{style}</style></head><body>{''.join(parts)}</body></html>")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sampler_uvm.reports.profile_report",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="the folder holding findings.json")
    args = parser.parse_args(argv)
    findings = args.out / "findings.json"
    if not findings.is_file():
        parser.error(f"{findings} does not exist: run python -m sampler_uvm.env.profile_run "
                     f"PROFILE... --out {args.out} first")
    try:
        verdicts = json.loads(findings.read_text())
    except json.JSONDecodeError as error:
        parser.error(f"{findings}: not JSON: {error}")
    page = args.out / "index.html"
    synthesis = (json.loads(PROFILE_TABLE_FILE.read_text()) if PROFILE_TABLE_FILE.is_file()
                 else {})
    page.write_text(render(verdicts, synthesis))
    print(f"report: {page}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
