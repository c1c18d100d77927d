"""Lanes per device: how many copies of a sampler a device holds, which resource stops the
next lane, and the samples per second that many lanes give at the configuration's placed clock.

A lane is a whole sampler, as axis_vndf_sampler_lanes builds it: every lane carries its own
shell (credits, valid chain, output FIFO), so LANES lanes take LANES times a top's resources.
The named configurations use their tops' rows; the sweep's other configurations their
ggx_vndf cost row with the rest of the paper top (the scramble chain and the shell, the same at
every configuration) added. The clock is the top's placed median for the named tops, and the
ggx_vndf block's (one seed, out of context) for the sweep's other configurations: an upper
bound for a top of theirs. The measured check is the two-lane paper top's own synthesis row
against twice the paper top's (two_lane_check).

Beside the devices, the CPU: the fastest software sampler a renderer would use (Mitsuba 3, C++
float32 caps, the compiled model) as the samplers bench last measured it on this machine
(build/results/samplers_bench.json, `python -m sampler_uvm.benches.bench_samplers`), each
device's samples/s as a multiple of it. The xc7z020 has lanes and no clock: the project's flow
places only ECP5 (no xc7 placer installs from PyPI), so its samples/s is not given.

    python -m sampler_uvm.stats.lanes
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass

from sampler_uvm.dut.model import PAPER_CONFIG
from sampler_uvm.flow import synth, toolchain
from sampler_uvm.stats import sweep

DEVICES = {"xc7z020": ("xc7", synth.XC7Z020_CAPACITY), "LFE5U-85F": ("ecp5", synth.ECP5_CAPACITY)}
FAMILIES = ("xc7", "ecp5")
TOPS = {config.name: top for top, config in synth.top_configs().items()}
TWO_LANES = "axis_vndf_sampler_lanes2_paper"  # the synthesis row of two paper lanes
# synthesis merges nothing across lanes, but it trims a few LUTs and flip-flops differently in
# each copy: the built top's LUT and FF counts are twice the top's to within this fraction; the
# DSP, multiplier and block RAM counts exactly
LOGIC_TOLERANCE = 0.01
EXACT = {"DSP48E1", "BRAM", "MULT18X18D", "DP16KD"}
SAMPLERS_BENCH = "samplers_bench"  # the samplers bench's record, its rows with their peers
SAMPLERS_BENCH_COMMAND = "python -m sampler_uvm.benches.bench_samplers"


@dataclass(frozen=True)
class CpuPeer:
    """The fastest software peer the samplers bench timed on this machine."""

    method: str
    samples_per_s: float
    spread: tuple[float, float]
    reproduce: str


@dataclass(frozen=True)
class DeviceLanes:
    device: str
    lanes: int
    binds: str  # the resource the next lane would overflow


def _minus(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    return {k: max(0, a[k] - b.get(k, 0)) for k in a}


def _plus(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    return {k: a[k] + b.get(k, 0) for k in a}


def fit(per_lane: dict[str, int], capacity: dict[str, int]) -> tuple[int, str]:
    """(lanes, the binding resource): the most lanes every resource holds."""
    room = {k: capacity[k] // per_lane[k] for k in capacity if per_lane.get(k)}
    binds = min(room, key=lambda k: room[k])
    return max(0, room[binds]), binds


def device_lanes(lane: dict[str, dict[str, int]]) -> list[DeviceLanes]:
    out = []
    for device, (family, capacity) in DEVICES.items():
        lanes, binds = fit(lane[family], capacity)
        out.append(DeviceLanes(device, lanes, binds))
    return out


def _rows_with_paper_top() -> tuple[dict[str, dict | None], dict]:
    """The current synthesis rows (a stale one None), and the paper top's."""
    rows = synth.current_rows()
    paper_top = rows.get(TOPS[PAPER_CONFIG.name])
    if paper_top is None:
        raise LookupError("the paper top's synthesis row is stale or missing (nox -s synth)")
    return rows, paper_top


def projections() -> list[dict]:
    """One row per configuration with a current cost: its lanes on each device and the ECP5
    samples/s at its placed clock; the named tops from their own rows."""
    rows, paper_top = _rows_with_paper_top()
    table = sweep.load_table()
    paper_core = table["cost"].get(PAPER_CONFIG.name)
    if paper_core is None:
        raise LookupError("the paper ggx_vndf's cost row is stale or missing (nox -s sweep)")
    around_core = {family: _minus(paper_top[family], paper_core[family]) for family in FAMILIES}
    out = []
    for config in sweep.CONFIGS:  # the named tops' configurations among them
        name = config.name
        top = rows.get(TOPS[name]) if name in TOPS else None
        if top is not None:
            lane = {family: top[family] for family in FAMILIES}
            fmax = top["fmax_mhz"]
        else:
            cost = sweep.current(table, config)[0]
            if cost is None:
                continue
            lane = {family: _plus(cost[family], around_core[family]) for family in FAMILIES}
            fmax = cost.get("fmax_mhz")
        fitted = device_lanes(lane)
        ecp5 = next(d for d in fitted if d.device == "LFE5U-85F")
        out.append({"config": name, "top": name in TOPS, "fmax_mhz": fmax,
                    **{f"{d.device} lanes": d.lanes for d in fitted},
                    **{f"{d.device} binds": d.binds for d in fitted},
                    "ECP5 samples/s": ecp5.lanes * fmax * 1e6 if fmax else None})
    return out


def cpu_peer() -> CpuPeer | None:
    """The fastest software peer in the samplers bench's last record (its rows marked peer
    that no FPGA clock gives), or None if the bench has not run here. A record that is not the
    bench's is a ValueError naming the file."""
    path = toolchain.results_dir() / f"{SAMPLERS_BENCH}.json"
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
        software = [row for row in record["rows"] if row["peer"] and "fmax_mhz" not in row]
        best = max(software, key=lambda row: row["samples_per_s"])
        return CpuPeer(best["method"], best["samples_per_s"],
                       (best["rate_min"], best["rate_max"]), record["reproduce"])
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise ValueError(f"{path} is not the samplers bench's record ({error!r}); run "
                         f"{SAMPLERS_BENCH_COMMAND} again") from error


def two_lane_check() -> list[dict]:
    """The two-lane paper top's synthesis row beside twice the paper top's, per family and
    resource, with whether it is within the tolerance (exact for DSP, multiplier and RAM)."""
    rows, one = _rows_with_paper_top()
    built = rows.get(TWO_LANES)
    if built is None:
        raise LookupError(f"the two-lane top's synthesis row ({TWO_LANES}) is stale or missing "
                          "(nox -s synth)")
    out = []
    for family in FAMILIES:
        for resource, measured in built[family].items():
            projected = 2 * one[family][resource]
            tolerance = 0 if resource in EXACT else LOGIC_TOLERANCE * projected
            out.append({"family": family, "resource": resource, "measured": measured,
                        "projected": projected,
                        "agrees": abs(measured - projected) <= tolerance})
    return out


def main() -> int:
    try:
        table = projections()
        cpu = cpu_peer()
    except (LookupError, ValueError) as error:
        print(f"lanes: {error}", file=sys.stderr)
        return 2
    print("lanes per device: a lane is a whole sampler, its shell included "
          "(axis_vndf_sampler_lanes); the ECP5 samples/s is its lanes x the placed clock; the "
          "xc7z020's is not given (no xc7 placer in the flow)")
    if cpu is None:
        print(f"CPU: not measured on this machine ({SAMPLERS_BENCH_COMMAND})")
    else:
        print(f"CPU: {cpu.method} {cpu.samples_per_s:.3g} samples/s [{cpu.spread[0]:.3g}, "
              f"{cpu.spread[1]:.3g}] on this machine ({cpu.reproduce})")
    width = max(len(row["config"]) for row in table) + len(" (top)")
    print(f"{'configuration':{width}s} {'xc7z020':>16s} {'LFE5U-85F':>18s} "
          f"{'ECP5 samples/s':>15s} {'x CPU':>7s}")
    for row in table:
        rate = row["ECP5 samples/s"]
        ratio = "-" if rate is None or cpu is None else f"{rate / cpu.samples_per_s:.2f}"
        print(f"{row['config'] + (' (top)' if row['top'] else ''):{width}s} "
              f"{row['xc7z020 lanes']:>3d} ({row['xc7z020 binds']:>10s}) "
              f"{row['LFE5U-85F lanes']:>3d} ({row['LFE5U-85F binds']:>12s}) "
              f"{'-' if rate is None else f'{rate:.3g}':>15s} {ratio:>7s}")
    try:
        check = two_lane_check()
    except LookupError as error:
        print(f"two-lane check: {error}")
        return 0
    print(f"two-lane paper top ({TWO_LANES}) against twice the paper top:")
    for row in check:
        print(f"  {row['family']:5s} {row['resource']:11s} {row['measured']:>7d} built "
              f"{row['projected']:>7d} projected  {'agrees' if row['agrees'] else 'DIFFERS'}")
    return 0 if all(row["agrees"] for row in check) else 1


if __name__ == "__main__":
    sys.exit(main())
