"""The environment regression: every case of CASES on each simulator and seed, a summary table,
the merged coverage and its HTML report, and the coverage goals checked.

    python -m sampler_uvm.env.regression [--seeds 1 2] [--simulators verilator icarus]
        [--scale 1.0] [--out build/env]

Exit status 1 if a run failed or a coverage goal was missed; every failing row prints the
command that reproduces it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sampler_uvm.dut import toolchain
from sampler_uvm.env.config import EnvConfig, Profile
from sampler_uvm.env.runner import EnvResult, default_build_root, run_env_test
from sampler_uvm.reports import coverage_html as report


@dataclass(frozen=True)
class Case:
    test: str
    level: str
    source: str
    sink: str
    count: int

    def name(self, simulator: str) -> str:
        return f"{self.test}-{self.level}-{simulator}-{self.source}-{self.sink}"


# The gate runs these on Verilator, and the ICARUS_CASES on Icarus too.
CASES = [
    Case("SmokeTest", "top", "none", "always", 256),
    Case("RandomTest", "top", "random", "random", 3000),
    Case("RandomTest", "top", "bursts", "periodic", 1500),
    Case("RandomTest", "top", "long_idles", "long_stalls", 1500),
    Case("RandomTest", "top", "none", "stall_when_full", 1500),
    Case("BackpressureTest", "top", "none", "random", 2000),
    Case("CornersTest", "top", "random", "random", 0),
    Case("InvalidInputsTest", "top", "random", "random", 700),
    Case("ResetDuringTrafficTest", "top", "none", "random", 1000),
    Case("CoverageClosureTest", "top", "none", "random", 6000),
    Case("SmokeTest", "block", "none", "always", 256),
    Case("RandomTest", "block", "random", "random", 2000),
    Case("CornersTest", "block", "random", "random", 0),
]
ICARUS_CASES = [c for c in CASES if c.level == "top" and (
    c.test in ("SmokeTest", "ResetDuringTrafficTest")
    or (c.test == "RandomTest" and c.source == "random"))]
SOAK = Case("SoakTest", "top", "random", "random", 100_000)


def case_config(case: Case, simulator: str, seed: int, out: Path, scale: float = 1.0,
                repro: str | None = None) -> EnvConfig:
    name = case.name(simulator)
    return EnvConfig(
        simulator=simulator, level=case.level, seed=seed, count=int(case.count * scale),
        source=Profile(kind=case.source, probability=0.3),
        sink=Profile(kind=case.sink, probability=0.3),
        coverage_file=str((out / "runs" / f"{name}-{seed}" / "coverage.yml").resolve()),
        repro=repro or (f"python -m sampler_uvm.env.regression --cases {name} --seeds {seed} "
                        "--waves"),
    )


def run_case(case: Case, simulator: str, seed: int, out: Path, scale: float = 1.0,
             repro: str | None = None, waves: bool = False) -> EnvResult:
    config = case_config(case, simulator, seed, out, scale, repro)
    return run_env_test(case.test, config, out, run_name=f"{case.name(simulator)}-{seed}",
                        waves=waves)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1])
    parser.add_argument("--simulators", nargs="+", default=list(toolchain.SIMULATORS))
    parser.add_argument("--cases", nargs="*", help="case names to run (default: all)")
    parser.add_argument("--scale", type=float, default=1.0, help="multiply request counts")
    parser.add_argument("--soak", action="store_true", help="run only the 10^5-request soak")
    parser.add_argument("--waves", action="store_true", help="record waves in each run folder")
    parser.add_argument("--out", type=Path, default=default_build_root())
    args = parser.parse_args()
    plan = []
    for simulator in args.simulators:
        if simulator == "icarus" and not toolchain.icarus_available():
            print(f"icarus: {toolchain.ICARUS_INSTALL_HINT}; its cases are not run")
            continue
        cases = [SOAK] if args.soak else (CASES if simulator == "verilator" else ICARUS_CASES)
        plan += [(c, simulator, seed) for seed in args.seeds for c in cases
                 if not args.cases or c.name(simulator) in args.cases]
    rows, files = [], []
    for number, (case, simulator, seed) in enumerate(plan, 1):
        start = time.monotonic()
        print(f"[{number}/{len(plan)}] {case.name(simulator)} seed {seed} ...", flush=True)
        result = run_case(case, simulator, seed, args.out, args.scale, waves=args.waves)
        config = case_config(case, simulator, seed, args.out, args.scale)
        rows.append((case.name(simulator), seed, result, time.monotonic() - start, config))
        if result.passed:
            files.append(config.coverage_file)
        else:
            print(result.tail(30))
    print(f"\n{'case':60s} {'seed':>5s} {'result':>7s} {'seconds':>8s}")
    for name, seed, result, seconds, _ in rows:
        print(f"{name:60s} {seed:5d} {'PASS' if result.passed else 'FAIL':>7s} {seconds:8.1f}")
    failed = [r for r in rows if not r[2].passed]
    summary = [{"case": name, "seed": seed, "simulator": config.simulator, "level": config.level,
                "rtl": config.rtl.name, "passed": result.passed, "seconds": round(seconds, 1),
                "run_dir": str(result.run_dir), "reproduce": config.repro}
               for name, seed, result, seconds, config in rows]
    (args.out / "regression.json").write_text(json.dumps(summary, indent=1))
    for name, seed, result, _, config in failed:
        print(f"FAILED {name} seed {seed}: log {result.run_dir / 'sim.log'}; reproduce: "
              f"{config.repro}")
    missing = []
    if files:
        database = report.merge(files, args.out / "coverage" / "merged.yml")
        page = report.write_html(database, args.out / "reports" / "coverage" / "index.html")
        missing = report.unmet(database)
        print(f"coverage of {len(files)} runs: {page}; {len(missing)} bins below goal"
              + (" (goals apply to the full regression, not to a soak alone)" if args.soak
                 else ""))
        for line in [] if args.soak else missing:
            print(f"  below goal: {line}")
    print(f"{len(rows) - len(failed)} passed, {len(failed)} failed")
    return 1 if failed or (missing and not args.soak) else 0


if __name__ == "__main__":
    sys.exit(main())
