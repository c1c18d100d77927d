"""Records the request distribution of a real renderer for scenes/cornell_box.toml: Mitsuba 3's
built-in Cornell box (`mi.cornell_box()`) with every wall and box made a rough GGX conductor, the
first hit of each camera ray at the film's 256 x 256 pixel centres, and at each hit the
roughness and the view in the surface's local frame (Mitsuba's `si.wi`), which is what the
sampler would be asked for there. The histogram (roughness x view polar angle, 1-degree bins)
goes to scenes/cornell_box_requests.json; the scene file draws its requests from it.

    python -m sampler_uvm.stats.cornell_box            # needs the software extra (mitsuba)
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

VARIANT = "scalar_rgb"  # the llvm variants crash on this machine's libLLVM 15 (bench_samplers)
# The roughness each surface gets: glossy walls, a near-mirror small box and a rough large box,
# so that the requests span the range a renderer sees (the built-in box is all diffuse). No two
# surfaces share a roughness: Mitsuba merges shapes of equal BSDFs into one unnamed shape.
ROUGHNESS = {"floor": 0.1, "ceiling": 0.3, "back": 0.05, "green-wall": 0.2, "red-wall": 0.25,
             "small-box": 0.02, "large-box": 0.5}
VIEW_BINS = 90  # 1-degree bins of the local view's polar angle, 0 .. 90
DEFAULT_OUT = Path(__file__).resolve().parents[1] / "scenes" / "cornell_box_requests.json"


def record() -> dict:
    import mitsuba as mi

    mi.set_variant(VARIANT)
    description = mi.cornell_box()
    for shape, alpha in ROUGHNESS.items():
        description[shape]["bsdf"] = {"type": "roughconductor", "distribution": "ggx",
                                      "alpha": alpha}
    scene = mi.load_dict(description)
    sensor = scene.sensors()[0]
    width, height = sensor.film().size()
    alpha_of = {shape.id(): ROUGHNESS[shape.id()] for shape in scene.shapes()
                if shape.id() in ROUGHNESS}
    counts = {shape: np.zeros(VIEW_BINS, dtype=np.int64) for shape in ROUGHNESS}
    missed = other = back_facing = 0
    for y in range(height):
        for x in range(width):
            ray, _ = sensor.sample_ray(0.0, 0.5, [(x + 0.5) / width, (y + 0.5) / height],
                                       [0.5, 0.5])
            hit = scene.ray_intersect(ray)
            if not hit.is_valid():
                missed += 1
                continue
            shape = hit.shape.id()
            if shape not in alpha_of:
                other += 1  # the light
                continue
            cos_theta = float(hit.wi[2])
            if cos_theta <= 0.0:
                back_facing += 1
                continue
            theta = math.degrees(math.acos(min(cos_theta, 1.0)))
            counts[shape][min(int(theta), VIEW_BINS - 1)] += 1
    return {"source": f"mitsuba {mi.__version__} {VARIANT}, mi.cornell_box(), {width} x "
                      f"{height} camera rays through the pixel centres, first hit",
            "view_edges_deg": list(range(VIEW_BINS + 1)),
            "surfaces": [{"shape": shape, "alpha": ROUGHNESS[shape],
                          "counts": counts[shape].tolist()} for shape in ROUGHNESS],
            "rays": width * height, "missed": missed, "light": other,
            "back_facing": back_facing}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args()
    histogram = record()
    args.out.write_text(json.dumps(histogram, indent=1) + "\n")
    hits = sum(sum(s["counts"]) for s in histogram["surfaces"])
    print(f"{hits} of {histogram['rays']} rays hit a rough surface ({histogram['light']} the "
          f"light, {histogram['missed']} nothing, {histogram['back_facing']} from behind); "
          f"histogram in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
