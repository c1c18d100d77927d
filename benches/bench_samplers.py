"""Software beside hardware: samples per second and accuracy of every way this project can draw
GGX visible normals, measured side by side on this machine in one run.

    python -m sampler_uvm.benches.bench_samplers [--count N] [--repeats R] [--seed S]

The same requests for all (random pixels and sample indices, log-uniform alpha 0.01-1, views 0-89
degrees): u0, u1 from the model's scrambled Sobol, given to the software samplers as floats and
to the hardware as the requests themselves. Each row's accuracy is measured against the float64
golden of its own mapping (caps, Heitz 2018, or Mitsuba 3's own, stats/mitsuba.py; Mitsuba's
claimed pdf is checked against the VNDF too): the angle error's median, 99.9th percentile and
maximum, and the mean signed error of each component with its 99% interval (its bias). Rates
are the median over interleaved repeats (every method once per round), with
their spread (min-max), and their ratio to the numpy float64 golden, the software a renderer
author would write first. The FPGA rows are the committed synthesis figures (nox -s synth for the
tops, nox -s sweep for every configuration's ggx_vndf): Fmax times one sample per clock, with the
bit-exact model's accuracy (the RTL equals it bit for bit).

Mitsuba 3 (the `mitsuba` wheel, extra "software") runs as a renderer would use it: its vectorised
llvm_ad_rgb variant where a libLLVM 19 is found (stats/mitsuba.py says how), on the requests
held as its own float32 arrays and repeated MITSUBA_REPEAT times, so that one call is long
enough to time (the numpy-to-Dr.Jit copies are not timed); else scalar_rgb, one Python call per
sample, on 1/MITSUBA_SHARE of them.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np
from scipy.stats import norm

from sampler_uvm.benches import figures, timing
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import arguments, batch, compiled_model, synth
from sampler_uvm.reports import results
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import golden, lanes, methods, mitsuba, sweep

MITSUBA_SHARE = 16  # Mitsuba's scalar variant samples this share of the requests (one call each)
MITSUBA_REPEAT = 16  # its vectorised variant samples the requests this many times per call
# the software a renderer would use instead of a top: with the named tops, the rows the figures
# record and the report sets beside the sweep (each row's "peer")
SOFTWARE_PEERS = ("Mitsuba 3", "C++ float32 caps", "compiled model")
Z99 = float(norm.ppf(0.995))


def accuracy(m: np.ndarray, reference: np.ndarray) -> dict[str, float]:
    with np.errstate(invalid="ignore"):
        angle = golden.angle_between(m, reference)
    finite = np.isfinite(angle)
    error = (m - reference)[finite]
    half_width = Z99 * error.std(axis=0, ddof=1) / np.sqrt(len(error))
    reach = np.abs(error.mean(axis=0)) + half_width
    return {"angle_median": float(np.median(angle[finite])),
            "angle_p999": float(np.quantile(angle[finite], 0.999)),
            "angle_max": float(angle[finite].max()), "no_answer": int((~finite).sum()),
            "bias_reach": float(reach.max())}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=arguments.positive, default=1 << 18)
    parser.add_argument("--repeats", type=timing.repeats, default=timing.MIN_REPEATS)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    args = parser.parse_args()
    command = (f"python -m sampler_uvm.benches.bench_samplers --count {args.count} --repeats "
               f"{args.repeats} --seed {args.seed}")
    print(f"seed {args.seed}, {args.count} requests, {args.repeats} interleaved repeats; "
          f"reproduce: {command}", flush=True)
    requests = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    requests["alpha"] = fixed_point.q31(10 ** np.random.default_rng(args.seed).uniform(
        -2, 0, args.count))
    rng = np.random.default_rng(args.seed + 1)
    requests["wi"] = fixed_point.q31(fixed_point.direction(
        np.radians(rng.uniform(0, 89, args.count)), rng.uniform(0, 2 * np.pi, args.count)))
    u0_u32, u1_u32 = model.scrambled_sobol(requests["sample_index"], requests["pixel_id"])
    u0, u1 = fixed_point.from_u32(u0_u32), fixed_point.from_u32(u1_u32)
    alpha, wi = fixed_point.from_q31(requests["alpha"]), fixed_point.from_q31(requests["wi"])
    references = {mapping: methods.GOLDEN_SAMPLERS[mapping](u0, u1, alpha, wi)
                  for mapping in ("dupuy_benyoub2023", "heitz2018")}
    references["mitsuba3"] = mitsuba.vndf_mitsuba3(u0, u1, alpha, wi)
    every = methods.all_methods()

    def software(name: str) -> Callable[[], np.ndarray]:
        return lambda: every[name].sample(u0, u1, alpha, wi)[0]

    def hardware(runner: Callable, config: model.SamplerConfig) -> Callable[[], np.ndarray]:
        return lambda: fixed_point.from_q31(runner(requests["sample_index"],
                                                   requests["pixel_id"], requests["alpha"],
                                                   requests["wi"], config)[0])

    # (name, mapping, run() -> m as float64 (or what convert turns into it), requests it takes)
    rows: list[tuple[str, str, Callable[[], object], int]] = [
        (label, every[name].mapping, software(name), args.count) for label, name in (
            ("C++ float32 caps", "dupuy_benyoub2023_f32"),
            ("C++ float32 Heitz 2018", "heitz2018_f32"),
            ("C++ float64 caps", "dupuy_benyoub2023_f64"),
            ("C++ float64 Heitz 2018", "heitz2018_f64"),
            ("numpy float64 caps (golden)", "dupuy_benyoub2023_golden"))]
    for config_name, config in model.CONFIGS.items():
        rows.append((f"bit-exact model {config_name}", "dupuy_benyoub2023",
                     hardware(model.sample, config), args.count))
        rows.append((f"compiled model {config_name}", "dupuy_benyoub2023",
                     hardware(compiled_model.sample, config), args.count))
        rows.append((f"Verilated batch runner {config_name}", "dupuy_benyoub2023",
                     hardware(batch.run_batch, config), args.count))
    peer, variant = mitsuba.sampler()
    convert: dict[str, Callable] = {}  # rows whose output needs a conversion to m after timing
    if peer is not None:
        label = f"Mitsuba 3 {peer.variant}"
        if peer.variant == mitsuba.LLVM_VARIANT:
            repeated = [np.tile(a, (MITSUBA_REPEAT,) + (1,) * (a.ndim - 1))
                        for a in (u0, u1, alpha, wi)]
            run, count = peer.prepare(*repeated), args.count * MITSUBA_REPEAT
        else:
            share = args.count // MITSUBA_SHARE
            run, count = peer.prepare(u0[:share], u1[:share], alpha[:share], wi[:share]), share
        m_probe, pdf_probe = peer.result(run())
        checked = min(count, args.count)
        consistency = np.abs(pdf_probe[:checked] / golden.vndf_pdf(
            m_probe[:checked], alpha[:checked], wi[:checked]) - 1)
        print(f"{label}: claimed pdf against the VNDF at its own m, median relative error "
              f"{np.median(consistency):.2e}, max {consistency.max():.2e}", flush=True)
        rows.append((label, "mitsuba3", run, count))
        convert[label] = lambda sampled: peer.result(sampled)[0]
    if peer is None or peer.variant != mitsuba.LLVM_VARIANT:
        print(f"Mitsuba 3: {variant}; its vectorised row is missing", flush=True)
    # the first, untimed call of each builds and loads what it needs
    timings, outputs = timing.interleaved({label: (run, count) for label, _, run, count in rows},
                                          args.repeats)
    for label, to_m in convert.items():
        outputs[label] = to_m(outputs[label])
    table: list[dict] = []
    for label, mapping, _, count in rows:
        checked = min(count, args.count)  # a repeated row's first repeat
        measured = accuracy(outputs[label][:checked], references[mapping][:checked])
        table.append({"method": label, "mapping": mapping,
                      "samples_per_s": timings[label].rate, "rate_min": timings[label].rate_min,
                      "rate_max": timings[label].rate_max, "requests": count, **measured})
    committed = synth.load_table()
    for config_name in model.CONFIGS:
        name = synth.top_block(config_name)
        row = committed.get(name) or {}
        fresh = row.get("key") == next(b for b in synth._blocks() if b.name == name).cache_key()
        fmax = row.get("fmax_mhz") if fresh else None
        model_row = next(r for r in table if r["method"] == f"bit-exact model {config_name}")
        table.append({**model_row, "method": f"FPGA {config_name} (ECP5 speed 6)",
                      "samples_per_s": float(fmax) * 1e6 if fmax else float("nan"),
                      "rate_min": float("nan"), "rate_max": float("nan"),
                      "fmax_mhz": fmax if fmax else "no committed figure for this RTL",
                      "top": config_name})
    # every swept configuration placed by nox -s sweep: its ggx_vndf datapath's Fmax, with the
    # bit-exact model's accuracy on these requests
    configs = {c.name: c for c in sweep.CONFIGS}
    for swept in sweep.rows():
        if swept["fmax_mhz"] is None:
            continue
        m = fixed_point.from_q31(compiled_model.ggx_vndf(u0_u32, u1_u32, requests["alpha"],
                                                         requests["wi"], configs[swept["config"]]))
        table.append({"method": f"FPGA {swept['config']} (ggx_vndf, ECP5 speed 6)",
                      "mapping": "dupuy_benyoub2023", "samples_per_s": swept["fmax_mhz"] * 1e6,
                      "rate_min": float("nan"), "rate_max": float("nan"), "requests": args.count,
                      **accuracy(m, references["dupuy_benyoub2023"]),
                      "fmax_mhz": swept["fmax_mhz"]})
    for row in table:
        row["peer"] = "top" in row or row["method"].startswith(SOFTWARE_PEERS)
    baseline = next(r["samples_per_s"] for r in table if "golden" in r["method"])
    print(f"\n{'method':38s} {'samples/s':>10s} {'spread':>21s} {'vs golden':>9s} "
          f"{'angle p50':>9s} {'p99.9':>9s} {'max':>9s} {'bias':>9s}")
    for r in table:
        print(f"{r['method']:38s} {r['samples_per_s']:10.3e} [{r['rate_min']:9.3e}, "
              f"{r['rate_max']:9.3e}] {r['samples_per_s'] / baseline:9.3f} "
              f"{r['angle_median']:9.2e} {r['angle_p999']:9.2e} {r['angle_max']:9.2e} "
              f"{r['bias_reach']:9.2e}")
    golden_row = "numpy float64 caps (golden)"
    figures.record("bench_samplers", [
        figures.Figure(row["method"], row["samples_per_s"], "samples/s",
                       (row["rate_min"], row["rate_max"]) if np.isfinite(row["rate_min"])
                       else None, golden_row, baseline)
        for row in table if row["peer"]], command)
    path = results.write(lanes.SAMPLERS_BENCH, {"test": "nox -s bench", "seed": args.seed,
                                            "reproduce": command, "rows": table,
                                            "repeats": args.repeats})
    print(f"recorded for the report: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
