"""Whether a mutant that survived the benches is equivalent, as far as the top can tell: the batch
runner (dut/batch.py) streams the same requests from the whole input space through the top built
from the mutant's RTL and from the original, with random backpressure, in the paper and the
high-precision configuration. The same responses and the same cycle count (so the same
throughput) make it equivalent; any difference is a gap in the tests, reported with the first
request that shows it. Mutants of modules outside the top (the block wrappers, axis_sobol) are
not judged here.

    python -m sampler_uvm.benches.equivalence --responses OUT.npz --count N --config NAME
        (one side of the comparison; run with SAMPLER_RTL_DIR pointing at the RTL to measure)
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from sampler_uvm.dut import batch, mutate, toolchain
from sampler_uvm.dut.model import HIGH_PRECISION_CONFIG, PAPER_CONFIG
from sampler_uvm.sequences import stimulus

TOP = "axis_vndf_sampler"
CONFIGS = {c.name: c for c in (PAPER_CONFIG, HIGH_PRECISION_CONFIG)}
STALL_PROBABILITY = 0.2
SEED = 11


def requests(count: int, seed: int = SEED) -> dict[str, np.ndarray]:
    """Half the stimulus of the top's benches (corners, error edges, log-uniform roughness, unit
    views), half uniform over every field's full range (most of it invalid or far from unit)."""
    rng = np.random.default_rng(seed)
    shaped = stimulus.sampler_requests(rng, count // 2)
    rest = count - count // 2
    uniform = {"sample_index": stimulus.random_u32(rng, rest),
               "pixel_id": stimulus.random_u32(rng, rest),
               "alpha": rng.integers(-(1 << 31), 1 << 31, rest, dtype=np.int64),
               "wi": rng.integers(-(1 << 31), 1 << 31, (rest, 3), dtype=np.int64)}
    return {k: np.concatenate([shaped[k], uniform[k]]) for k in shaped}


def _responses(rtl: Path, build_root: Path, count: int, config: str, out: Path) -> None:
    """One side, in a child process: SAMPLER_RTL_DIR is read when the package is imported."""
    env = {**os.environ, "SAMPLER_RTL_DIR": str(rtl)}
    subprocess.run([sys.executable, "-m", "sampler_uvm.benches.equivalence", "--responses",
                    str(out), "--count", str(count), "--config", config,
                    "--build-root", str(build_root)], env=env, check=True,
                   capture_output=True, text=True)


def _original(root: Path, count: int, config: str) -> Path:
    """The original RTL's responses, computed once per session folder."""
    path = root / f"original-{config}-{count}.npz"
    if not path.exists():
        _responses(toolchain.RTL_DIR, root / "original-build", count, config, path)
    return path


def prepare(root: Path, count: int = 10**6, configs: tuple[str, ...] = tuple(CONFIGS)) -> None:
    """The original's responses of every configuration, before checks run side by side."""
    root.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(len(configs)) as pool:
        list(pool.map(lambda name: _original(root, count, name), configs))


def check(mutant: mutate.Mutant, work: Path, count: int = 10**6,
          configs: tuple[str, ...] = tuple(CONFIGS)) -> tuple[bool, str]:
    """(equivalent, what was seen) for one mutant inside the top."""
    if Path(mutant.file).stem not in toolchain.module_hierarchy()[TOP]:
        raise ValueError(f"{mutant.diff()}: {mutant.file} is not inside {TOP}")
    rtl = mutant.apply(toolchain.RTL_DIR, work / "rtl")
    for name in configs:
        original = _original(work.parent, count, name)  # shared by the session
        mutated = work / f"mutant-{name}.npz"
        try:
            _responses(rtl, work / "build", count, name, mutated)
        except subprocess.CalledProcessError as error:
            tail = (error.stdout + error.stderr).strip().splitlines()[-1:] or ["no output"]
            return False, f"{name}: the mutant's top failed in the batch runner: {tail[0]}"
        a, b = np.load(original), np.load(mutated)
        differs = np.flatnonzero(np.any(a["m"] != b["m"], axis=1) | (a["error"] != b["error"]))
        if len(differs):
            first = int(differs[0])
            return False, (f"{name}: {len(differs)} of {count} responses differ, first request "
                           f"{first}: m {b['m'][first].tolist()} error {bool(b['error'][first])}"
                           f", original m {a['m'][first].tolist()} error "
                           f"{bool(a['error'][first])}")
        if int(a["cycles"]) != int(b["cycles"]):
            return False, (f"{name}: responses identical, but {int(b['cycles'])} cycles against "
                           f"the original's {int(a['cycles'])} (throughput differs)")
    return True, (f"{count} requests bit-exact and cycle-exact in {', '.join(configs)} with "
                  f"backpressure {STALL_PROBABILITY}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--responses", type=Path, required=True)
    parser.add_argument("--count", type=int, default=10**6)
    parser.add_argument("--config", choices=sorted(CONFIGS), default=PAPER_CONFIG.name)
    parser.add_argument("--build-root", type=Path, default=batch.default_build_root())
    args = parser.parse_args(argv)
    req = requests(args.count)
    m, error, cycles = batch.stream_batch(req["sample_index"], req["pixel_id"], req["alpha"],
                                          req["wi"], CONFIGS[args.config], STALL_PROBABILITY,
                                          SEED, args.build_root, workers=2)
    np.savez(args.responses, m=m, error=error, cycles=cycles)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
