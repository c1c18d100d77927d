"""Lanes per device, projected from the measured blocks: how many copies of the datapath a
device holds beside one shared shell, which resource stops the next lane, and the samples per
second that many lanes give at the configuration's placed clock. A projection, said as one: no
multi-lane top is built or placed yet (the issue "Headroom and lanes"); it tells which resource
binds before one is.

A lane is the datapath of one sampler: the configuration's ggx_vndf row (the sweep's cost row;
the tops' own rows for the two named configurations) with the scramble chain in front of it
(the paper top's row less its ggx_vndf and its shell, the same at every configuration) and its
share of the output FIFO (the shell's block RAM: the FIFO widens by a response per lane). The
shell's logic is shared. The clock is the top's placed median for the two tops, and the
ggx_vndf block's (one seed, out of context) for the sweep's other configurations: an upper
bound for a top of theirs.

    python -m sampler_uvm.stats.lanes
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from sampler_uvm.dut.model import HIGH_PRECISION_CONFIG, PAPER_CONFIG
from sampler_uvm.flow import synth
from sampler_uvm.stats import sweep

DEVICES = {"xc7z020": ("xc7", synth.XC7Z020_CAPACITY), "LFE5U-85F": ("ecp5", synth.ECP5_CAPACITY)}
RAMS = {"xc7": "BRAM", "ecp5": "DP16KD"}  # the shell's part that grows with the lanes
TOPS = {PAPER_CONFIG.name: "axis_vndf_sampler_paper",
        HIGH_PRECISION_CONFIG.name: "axis_vndf_sampler_high_precision"}
SHELL = "axis_pipeline_shell"


@dataclass(frozen=True)
class DeviceLanes:
    device: str
    lanes: int
    binds: str  # the resource the next lane would overflow
    per_lane: dict[str, int]


def _minus(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    return {k: max(0, a[k] - b.get(k, 0)) for k in a}


def _plus(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    return {k: a[k] + b.get(k, 0) for k in a}


def fit(per_lane: dict[str, int], shared: dict[str, int], capacity: dict[str, int]
        ) -> tuple[int, str]:
    """(lanes, the binding resource): the most lanes every resource holds beside shared."""
    room = {k: (capacity[k] - shared.get(k, 0)) // per_lane[k]
            for k in capacity if per_lane.get(k)}
    binds = min(room, key=lambda k: room[k])
    return max(0, room[binds]), binds


def device_lanes(lane: dict[str, dict[str, int]], shell: dict) -> list[DeviceLanes]:
    out = []
    for device, (family, capacity) in DEVICES.items():
        ram = RAMS[family]
        shared = {k: v for k, v in shell[family].items() if k != ram}
        per_lane = {**lane[family], ram: lane[family].get(ram, 0) + shell[family].get(ram, 0)}
        lanes, binds = fit(per_lane, shared, capacity)
        out.append(DeviceLanes(device, lanes, binds, per_lane))
    return out


def projections() -> list[dict]:
    """One row per configuration with a current cost: its lanes on each device and the ECP5
    samples/s at its placed clock; the named tops from their own rows."""
    rows = synth.current_rows()
    table = sweep.load_table()
    shell, paper_top = rows.get(SHELL), rows.get(TOPS[PAPER_CONFIG.name])
    paper_core = table["cost"].get(PAPER_CONFIG.name)
    if shell is None or paper_top is None or paper_core is None:
        raise LookupError("the shell's, the paper top's or the paper ggx_vndf's synthesis row "
                          "is stale or missing (nox -s synth; nox -s sweep)")
    chain = {family: _minus(_minus(paper_top[family], paper_core[family]), shell[family])
             for family in RAMS}
    out = []
    for config in sweep.CONFIGS:
        name = config.name
        top = rows.get(TOPS[name]) if name in TOPS else None
        if top is not None:
            lane = {family: _minus(top[family], shell[family]) for family in RAMS}
            fmax = top["fmax_mhz"]
        else:
            cost = sweep.current(table, config)[0]
            if cost is None:
                continue
            lane = {family: _plus(cost[family], chain[family]) for family in RAMS}
            fmax = cost.get("fmax_mhz")
        fitted = device_lanes(lane, shell)
        ecp5 = next(d for d in fitted if d.device == "LFE5U-85F")
        out.append({"config": name, "top": name in TOPS, "fmax_mhz": fmax,
                    **{f"{d.device} lanes": d.lanes for d in fitted},
                    **{f"{d.device} binds": d.binds for d in fitted},
                    "ECP5 samples/s": ecp5.lanes * fmax * 1e6 if fmax else None})
    return out


def main() -> int:
    try:
        table = projections()
    except LookupError as error:
        print(f"lanes: {error}", file=sys.stderr)
        return 2
    print("lanes per device, projected from the blocks' rows (no multi-lane top is placed): "
          "a lane is the datapath and the scramble chain with its share of the output FIFO")
    print(f"{'configuration':30s} {'xc7z020':>16s} {'LFE5U-85F':>18s} {'ECP5 samples/s':>15s}")
    for row in table:
        rate = row["ECP5 samples/s"]
        print(f"{row['config'] + (' (top)' if row['top'] else ''):30s} "
              f"{row['xc7z020 lanes']:>3d} ({row['xc7z020 binds']:>8s}) "
              f"{row['LFE5U-85F lanes']:>3d} ({row['LFE5U-85F binds']:>10s}) "
              f"{'-' if rate is None else f'{rate:.3g}':>15s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
