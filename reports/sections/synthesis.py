"""Synthesis of every block and top against the targets."""

from __future__ import annotations

from typing import Any

import pandas as pd

from sampler_uvm.flow import synth
from sampler_uvm.reports.page import Report
from sampler_uvm.stats import lanes


def _critical_path_text(path: dict | None) -> str:
    """What binds a block's clock: from register to register, the RTL lines, logic / routing."""
    if not path:
        return ""
    through = f" via {', '.join(path['through'])}" if path["through"] else ""
    return (f"{path['from']} -> {path['to']}{through} ({path['ns']:.1f} ns: "
            f"{path['logic_ns']:.1f} logic, {path['routing_ns']:.1f} routing)")


def synthesis_section(report: Report) -> None:
    """The committed synthesis figures of this RTL (measurements/synthesis.json, nox -s synth): each
    block's row, '-' where the RTL changed since it was synthesised, and the tops' targets."""
    report.heading("Synthesis: cost and clock of each block, and the tops' targets")
    rows = synth.current_rows()
    blocks: list[dict[str, Any]] = []
    for name, row in rows.items():
        if row is None:
            blocks.append({"block": name, "status": "stale or never run (nox -s synth -- "
                                                    f"--only {name})"})
            continue
        blocks.append({"block": name, "status": "current", **{f"xc7 {k}": v for k, v in
                                                              row["xc7"].items()},
                       **{f"ecp5 {k}": v for k, v in row["ecp5"].items()},
                       "Fmax MHz": row.get("fmax_mhz"),
                       "of its primitive's ceiling": synth.ceiling_text(row)
                       if name in synth.TOP_TARGETS else None,
                       "LATENCY": row.get("latency"),
                       "critical path": _critical_path_text(row.get("critical_path"))})
    report.table(pd.DataFrame(blocks))
    targets = pd.DataFrame(synth.target_rows(rows))
    report.table(targets)
    stale = sum(row is None for row in rows.values())
    if stale:
        report.summary.warnings.append(f"synthesis: {stale} of {len(rows)} blocks have no "
                                       "figures for this RTL (nox -s synth)")
    report.summary.headlines.append(("synthesis targets met", f"{int(targets.met.sum())} of "
                                                              f"{len(targets)}"))
    _lanes(report)


def _lanes(report: Report) -> None:
    """Lanes per device, projected, beside the fastest software sampler on this machine."""
    try:
        projected = pd.DataFrame(lanes.projections())
        cpu = lanes.cpu_peer()
    except (LookupError, ValueError) as error:
        report.text(f"Lanes per device: not projected: {error}")
        return
    if cpu is not None:
        projected["x CPU"] = projected["ECP5 samples/s"] / cpu.samples_per_s
    report.text("Lanes per device: a lane is a whole sampler, its shell included, as "
                "axis_vndf_sampler_lanes builds it; the ECP5 samples/s is lanes x the "
                "configuration's placed clock (the xc7z020's is not given: the flow places "
                "only ECP5)"
                + (f". Beside it, the fastest software sampler on this machine: {cpu.method}, "
                   f"{cpu.samples_per_s:.3g} samples/s (nox -s bench)" if cpu else
                   f". The CPU's figure is not measured here ({lanes.SAMPLERS_BENCH_COMMAND})"))
    report.table(projected)
    try:
        check = pd.DataFrame(lanes.two_lane_check())
    except LookupError as error:
        report.text(f"The two-lane top: not measured: {error}")
        return
    report.text(f"The two-lane paper top ({lanes.TWO_LANES}) as synthesised, against twice the "
                "paper top's row (DSP, multipliers and block RAM exactly, logic within "
                f"{lanes.LOGIC_TOLERANCE:.0%})")
    report.table(check)
