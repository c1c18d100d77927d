"""Transactions per second of a top-level environment test beside a bare cocotb loop driving the
same DUT with the same requests, in one run: interleaved repeats, median and spread.

    python -m sampler_uvm.benches.bench_env [--count N] [--repeats 5] [--simulator verilator]

All runs are gap-free with tready always high and all check every response against the model;
the figure is wall-clock seconds of each cocotb test as cocotb reports it. One run of each is
noisy on a shared machine (0.44 to 0.77 in three runs), so the ratio is taken per round of
neighbouring runs and summarised over the rounds. The target's baseline is the bare loop as any
cocotb test reads pins (`pin.value`); beside it, the ratio to the same loop reading through the
environment's reader (env.bus.read, the simulator's string parsed directly) is the cost of the
environment's skeleton alone: the drivers, monitors and checkers on their analysis ports.
"""

from __future__ import annotations

import argparse
import statistics
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from sampler_uvm.benches import figures, timing
from sampler_uvm.env.runner import TEST_MODULE, default_build_root, run_env_test
from sampler_uvm.flow import arguments, toolchain
from sampler_uvm.vocabulary.run_config import EnvConfig

BARE_MODULE = "sampler_uvm.benches.bare_loop"
TARGET_RATIO = 0.8
# rounds whose ratios spread by more than this share of their median give no figure yet
STABLE_SPREAD = 0.2


def _test_seconds(run_dir: Path) -> float:
    cases = ElementTree.parse(run_dir / "results.xml").getroot().iter("testcase")
    return sum(float(case.get("time", 0)) for case in cases)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=arguments.positive, default=20_000)
    parser.add_argument("--repeats", type=timing.repeats, default=5)
    parser.add_argument("--simulator", default="verilator", choices=toolchain.SIMULATORS)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    args = parser.parse_args()
    build_root = default_build_root()
    config = EnvConfig(simulator=args.simulator, seed=args.seed, count=args.count,
                       repro="python -m sampler_uvm.benches.bench_env")
    print(f"seed {args.seed}, {args.count} requests, {args.simulator}, {args.repeats} "
          "interleaved rounds")
    runs = {"environment (SoakTest)": ("SoakTest", TEST_MODULE, "bench-env"),
            "bare cocotb loop": ("BareLoop", BARE_MODULE, "bare-loop"),
            "bare loop, the env's reads": ("BareLoopFastReads", BARE_MODULE, "bare-loop-fast")}
    rates: dict[str, list[float]] = {name: [] for name in runs}
    for repeat in range(args.repeats):
        for name, (test, module, folder) in runs.items():
            # optimised at any count: what is measured is the environment, not -O0's model
            run = run_env_test(test, config, build_root, run_name=f"{folder}-{args.simulator}",
                               test_module=module, optimised=True)
            if not run.passed:
                raise SystemExit(f"{test} failed:\n{run.tail()}")
            rates[name].append(args.count / _test_seconds(run.run_dir))
        env, bare, bare_fast = (values[-1] for values in rates.values())
        print(f"  round {repeat + 1}: environment / bare loop {env / bare:.2f}, / bare loop "
              f"with the environment's reads {env / bare_fast:.2f}", flush=True)
    env_rates, bare_rates, fast_rates = rates.values()
    ratios = [e / b for e, b in zip(env_rates, bare_rates, strict=True)]
    skeleton_ratios = [e / b for e, b in zip(env_rates, fast_rates, strict=True)]
    skeleton = statistics.median(skeleton_ratios)
    print(f"{'':28s} {'median req/s':>13s} {'min':>9s} {'max':>9s}")
    for name, values in rates.items():
        print(f"{name:28s} {statistics.median(values):13.0f} {min(values):9.0f} "
              f"{max(values):9.0f}")
    median = statistics.median(ratios)
    spread = (max(ratios) - min(ratios)) / median
    print(f"environment / bare loop: median {median:.2f} (min {min(ratios):.2f}, max "
          f"{max(ratios):.2f}; target >= {TARGET_RATIO}); against the bare loop with the "
          f"environment's pin reader {skeleton:.2f} (the skeleton alone)")
    if spread > STABLE_SPREAD:
        print(f"the rounds' ratios spread by {spread:.0%} of their median (more than "
              f"{STABLE_SPREAD:.0%}): not a figure yet; run longer (--count) or on a quieter "
              f"machine")
    figures.record("bench_env", [
        figures.Figure("environment (SoakTest) / bare cocotb loop", median, "ratio",
                       (min(ratios), max(ratios)), "bare cocotb loop", None, TARGET_RATIO,
                       reason=f"rounds spread {spread:.0%}, not a figure yet"
                       if spread > STABLE_SPREAD else "the environment's per-cycle Python work "
                       "(observers on every HandshakeSample) against the bare loop's"),
        figures.Figure("environment / bare loop with the environment's reads", skeleton,
                       "ratio", (min(skeleton_ratios), max(skeleton_ratios)),
                       "bare loop reading through env.bus.read")],
        f"python -m sampler_uvm.benches.bench_env --count {args.count} --repeats "
        f"{args.repeats} --seed {args.seed} --simulator {args.simulator}")


if __name__ == "__main__":
    main()
