"""Transactions per second of a top-level environment test beside a bare cocotb loop driving the
same DUT with the same requests, in one run.

    python -m sampler_uvm.env.bench_env [--count N] [--simulator verilator] [--seed S]

Both runs are gap-free with tready always high and both check every response against the
model; the figure is wall-clock seconds of each cocotb test as cocotb reports it.
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from sampler_uvm.dut import toolchain
from sampler_uvm.env.config import EnvConfig
from sampler_uvm.env.runner import default_build_root, run_env_test

TARGET_RATIO = 0.5


def _test_seconds(run_dir: Path) -> float:
    cases = ElementTree.parse(run_dir / "results.xml").getroot().iter("testcase")
    return sum(float(case.get("time", 0)) for case in cases)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20_000)
    parser.add_argument("--simulator", default="verilator", choices=toolchain.SIMULATORS)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    build_root = default_build_root()
    config = EnvConfig(simulator=args.simulator, seed=args.seed, count=args.count,
                       repro="python -m sampler_uvm.env.bench_env")
    env = run_env_test("SoakTest", config, build_root, run_name=f"bench-env-{args.simulator}")
    if not env.passed:
        raise SystemExit(f"environment run failed:\n{env.tail()}")
    bare = run_env_test("BareLoop", config, build_root, run_name=f"bare-loop-{args.simulator}",
                        test_module="sampler_uvm.env.bare_loop")
    if not bare.passed:
        raise SystemExit(f"bare loop failed:\n{bare.tail()}")
    env_seconds, bare_seconds = _test_seconds(env.run_dir), _test_seconds(bare.run_dir)
    env_rate, bare_rate = args.count / env_seconds, args.count / bare_seconds
    print(f"seed {args.seed}, {args.count} requests, {args.simulator}")
    print(f"{'':28s} {'seconds':>9s} {'requests/s':>11s}")
    print(f"{'environment (SoakTest)':28s} {env_seconds:9.2f} {env_rate:11.0f}")
    print(f"{'bare cocotb loop':28s} {bare_seconds:9.2f} {bare_rate:11.0f}")
    print(f"environment / bare loop: {env_rate / bare_rate:.2f} (target >= {TARGET_RATIO})")


if __name__ == "__main__":
    main()
