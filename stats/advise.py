"""The precision advisor: the cheapest hardware configuration a scene needs, and the evidence.

    python -m sampler_uvm.stats.advise scenes/film.toml [--seed N] [--precision P]

The candidates are the configuration sweep's rows that have a cost and emitted no impossible
sample on the support grid (stats/sweep.py; an impossible sample has no density, so a
renderer's weight for it is a division by zero at any spp), cheapest first by DSP48E1, then
LUT. Each is judged on the scene's own test (stats/scenes.py): its image
error against the float64 golden's on the same points must stay under the scene's error budget
(a fraction of the estimator's measured error at the scene's spp, with 99% confidence), and its
chi-square detectability N* must lie beyond the scene's spp (one pixel's samples cannot tell its
distribution from the VNDF). The first that passes is advised; the one before it in cost order,
the next cheaper, is shown failing (or the cheapest passes, and that is said). The test's sizes
come from the scene: pixels from the precision wanted on the error ratio, samples from them x
spp, the reference from REFERENCE_FACTOR x spp points per pixel.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.flow import arguments
from sampler_uvm.stats import scenes, sweep


@dataclass
class Judged:
    row: dict
    verdict: scenes.SceneVerdict
    detect_ok: bool  # N* beyond the scene's spp

    @property
    def passes(self) -> bool:
        return self.verdict.passes and self.detect_ok


@dataclass
class Advice:
    scene: scenes.Scene
    judged: list[Judged]  # in cost order, up to and including the advised one
    not_costed: list[str]  # sweep configurations without a cost row (not candidates)
    unsupported: list[str]  # costed, with impossible samples or no current support row
    front: list[str]  # the sweep's Pareto front
    pixels: int  # the test's
    estimator_rmse: float
    seconds: float

    @property
    def advised(self) -> Judged | None:
        return self.judged[-1] if self.judged and self.judged[-1].passes else None

    @property
    def next_cheaper(self) -> Judged | None:
        return self.judged[-2] if self.advised and len(self.judged) > 1 else None

    @property
    def next_cheaper_on_front(self) -> Judged | None:
        """The most expensive Pareto-front member below the advised one (judged, so failed)."""
        below = self.judged[:-1] if self.advised else []
        return next((item for item in reversed(below) if item.row["config"] in self.front),
                    None)


def cost_order(table_rows: list[dict]) -> list[dict]:
    """The candidates, cheapest first: costed, and no impossible sample on the support grid."""
    return sorted((r for r in table_rows if r["DSP48E1"] is not None and r["impossible"] == 0),
                  key=lambda r: (r["DSP48E1"], r["LUT"], r["config"]))


def advise(scene: scenes.Scene, table_rows: list[dict], configs: dict[str, SamplerConfig],
           seed: int, pixels: int | None = None, progress=None) -> Advice:
    """Judge the costed configurations cheapest first until one passes the scene: every one
    cheaper than the advised is judged and fails, the front's members among them."""
    started = time.monotonic()
    prepared = scenes.prepare(scene, seed, pixels)
    judged: list[Judged] = []
    for row in cost_order(table_rows):
        verdict = scenes.judge(prepared, configs[row["config"]])
        judged.append(Judged(row, verdict, sweep.detect_rank(row) > scene.spp))
        if progress:
            progress(f"  {verdict.describe()}; N* {_n_star(row)}")
        if judged[-1].passes:
            break
    return Advice(scene, judged, [r["config"] for r in table_rows if r["DSP48E1"] is None],
                  [r["config"] for r in table_rows
                   if r["DSP48E1"] is not None and r["impossible"] != 0],
                  sweep.pareto_front(table_rows), len(prepared.pixel_id),
                  prepared.estimator_rmse, time.monotonic() - started)


def _n_star(row: dict) -> str:
    """The N* a scene's spp is judged against: the earlier of the point's and the grid's."""
    if row["bias_worst"] is None:
        return "not measured"
    rank = sweep.detect_rank(row)
    return "> largest N tested" if rank == float("inf") else f"{rank:.3g}"


def report(advice: Advice, seed: int) -> str:
    scene = advice.scene
    lines = [f"scene {scene.name} ({scene.path}): {scene.description}",
             f"  spp {scene.spp}, budget {scene.error_budget:g} x the estimator's error; test: "
             f"{advice.pixels} pixels (precision {scene.precision:g}), "
             f"{advice.pixels * scene.spp} samples per configuration, reference "
             f"{scenes.REFERENCE_FACTOR} x spp per pixel; seed {seed}; {advice.seconds:.0f} s",
             f"  the estimator's own RMSE at {scene.spp} spp (float64 golden against the "
             f"reference): {advice.estimator_rmse:.3g}"]
    for item in advice.judged:
        row = item.row
        lines.append(f"  {row['DSP48E1']:3d} DSP48E1 {row['LUT']:6d} LUT  "
                     f"{item.verdict.describe()}; N* {_n_star(row)}"
                     f"{'' if item.detect_ok else ' (detectable at the scene spp: fails)'}")
    if advice.not_costed:
        lines.append("  not candidates (no cost row: nox -s sweep): "
                     + ", ".join(advice.not_costed))
    if advice.unsupported:
        lines.append("  not candidates (impossible samples on the support grid, or its row "
                     "stale: nox -s sweep): " + ", ".join(advice.unsupported))
    advised = advice.advised
    if advised is None:
        lines.append("  no configuration passes this scene")
        return "\n".join(lines)
    lines.append(f"advised: {advised.row['config']} ({advised.row['DSP48E1']} DSP48E1, "
                 f"{advised.row['LUT']} LUT)")
    cheaper, on_front = advice.next_cheaper, advice.next_cheaper_on_front
    if cheaper:
        lines.append(f"  the next cheaper, {cheaper.row['config']}, fails the scene")
    elif advice.unsupported:
        lines.append("  it is the cheapest candidate: every cheaper configuration emits "
                     "impossible samples")
    else:
        lines.append("  it is the cheapest configuration swept: every configuration passes "
                     "this scene")
    if on_front is not None:
        lines.append(f"  the next cheaper on the Pareto front, {on_front.row['config']}, fails: "
                     f"{on_front.verdict.describe()}")
    return "\n".join(lines)


def advice_key(scene: scenes.Scene, judged_rows: list[dict]) -> str:
    """What the advice depends on: the scene file, the scene test's source, and the sweep rows'
    keys (a row that changed, or a configuration that got a cost, makes the advice stale)."""
    digest = hashlib.sha256()
    for path in (scene.path, Path(scenes.__file__), Path(__file__)):
        if path is not None:
            digest.update(path.read_bytes() + b"\0")
    digest.update(json.dumps(judged_rows, sort_keys=True, default=str).encode())
    return digest.hexdigest()[:16]


def record(advice: Advice, seed: int) -> dict:
    """The advice as the report shows it, keyed so that a changed sweep or scene shows stale."""
    def verdict(item: Judged) -> dict:
        v = item.verdict
        return {"config": v.config, "DSP48E1": item.row["DSP48E1"], "LUT": item.row["LUT"],
                "ratio": v.ratio, "ratio_low": v.ratio_interval[0],
                "ratio_high": v.ratio_interval[1], "datapath_rmse": v.datapath_rmse,
                "datapath_mean": v.datapath_mean, "n_star": item.row["n_star"],
                "grid_n_star": item.row.get("grid_n_star"),
                "detect_ok": item.detect_ok, "passes": item.passes}
    return {"key": advice_key(advice.scene, current_keys()), "scene": advice.scene.name,
            "spp": advice.scene.spp, "budget": advice.scene.error_budget, "seed": seed,
            "pixels": advice.pixels, "estimator_rmse": advice.estimator_rmse,
            "judged": [verdict(item) for item in advice.judged],
            "advised": advice.advised.row["config"] if advice.advised else None,
            "unsupported": advice.unsupported,
            "next_cheaper_on_front": (advice.next_cheaper_on_front.row["config"]
                                      if advice.next_cheaper_on_front else None),
            "reproduce": f"python -m sampler_uvm.stats.advise {advice.scene.path} --seed {seed}"
                         f" --precision {advice.scene.precision:g}"}


def current_keys() -> list[dict]:
    """The keys of the sweep's current rows in configuration order (None where a row is stale
    or missing), so that an RTL or model change makes the advice stale too."""
    table = sweep.load_table()
    keys = []
    for config in sweep.CONFIGS:
        cost, accuracy = sweep.current(table, config)
        support_row = sweep.current_support(table, config)
        grid_row = sweep.current_grid(table, config)
        keys.append({"config": config.name, "cost": cost["key"] if cost else None,
                     "accuracy": accuracy["key"] if accuracy else None,
                     "support": support_row["key"] if support_row else None,
                     "grid": grid_row["key"] if grid_row else None})
    return keys


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", type=Path)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--precision", type=float,
                        help="relative 99%% interval wanted on the error ratio (the scene's)")
    args = parser.parse_args()
    scene = scenes.load(args.scene)
    if args.precision:
        scene = dataclasses.replace(scene, precision=args.precision)
    table_rows = sweep.rows()
    if all(r["DSP48E1"] is None for r in table_rows):
        print(f"no configuration of the sweep has a current cost row in {sweep.TABLE_FILE}: "
              f"run nox -s sweep", file=sys.stderr)
        return 2
    print(f"advising {scene.name}, seed {args.seed} ...", file=sys.stderr, flush=True)
    advice = advise(scene, table_rows, {c.name: c for c in sweep.CONFIGS}, args.seed,
                    progress=lambda line: print(line, file=sys.stderr, flush=True))
    print(report(advice, args.seed))
    sweep.store(("advice", scene.name), record(advice, args.seed))
    print(f"recorded in {sweep.TABLE_FILE} (advice.{scene.name}) for the report")
    return 0 if advice.advised else 1


if __name__ == "__main__":
    sys.exit(main())
