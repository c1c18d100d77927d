"""The recorded rows carried over an RTL change that keeps the design, by proof (flow/carry.py):
the synthesis table's rows, the sweep's cost rows, and the scene advice whose judged rows were
all carried.

    python -m sampler_uvm.stats.carry --from REVISION
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sampler_uvm.flow import carry
from sampler_uvm.stats import advise, scenes, sweep


def carry_sweep(judge: carry.Judge) -> None:
    with carry.rtl_at(judge.old):
        old_keys = advise.current_keys()
    # each row written back on its own under the table's lock (sweep.store), so a sweep or an
    # advice run writing the same file meanwhile keeps its rows
    table = sweep.load_table()
    for config in sweep.CONFIGS:
        row = table["cost"].get(config.name)
        if row is not None:
            print(f"sweep {config.name}: {carry.carry_row(row, sweep.cost_block(config), judge)}",
                  flush=True)
            sweep.store(("cost", config.name), row)
    new_keys = advise.current_keys()
    for path in scenes.shipped():
        scene = scenes.load(path)
        advice = table.get("advice", {}).get(scene.name)
        if advice is None or advice["key"] == advise.advice_key(scene, new_keys):
            continue
        if advice["key"] != advise.advice_key(scene, old_keys):
            print(f"advice {scene.name}: stale, and not recorded at the revision given")
            continue
        measured_key = advice.get("carried", {}).get("measured_key", advice["key"])
        advice["key"] = advise.advice_key(scene, new_keys)
        advice["carried"] = {"measured_key": measured_key,
                             "proof": "every sweep row it judged carried"}
        sweep.store(("advice", scene.name), advice)
        print(f"advice {scene.name}: carried", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="revision", required=True,
                        help="the git revision whose RTL the stale rows were measured at")
    parser.add_argument("--work", type=Path, default=Path("build/carry"))
    args = parser.parse_args(argv)

    def carry_all(judge: carry.Judge) -> None:
        carry.carry_synthesis(judge)
        carry_sweep(judge)

    return carry.carry_table(args.revision, args.work, carry_all)


if __name__ == "__main__":
    raise SystemExit(main())
