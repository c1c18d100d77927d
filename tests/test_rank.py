"""Tests ranked by what they add (env/rank.py): the greedy set reaches every bin the whole
regression reaches, unique contributions are the bins no other run reaches, and the quick plan
it writes is the plan the regression's --quick runs."""

from __future__ import annotations

import json

import pytest
import yaml

from sampler_uvm.coverage.points import ALL_POINTS
from sampler_uvm.env import rank, regression

ALPHA = ALL_POINTS["sampler.alpha"]  # goal 5
LABELS = ALPHA.labels


def _run(case: str, seed: int, seconds: float, **hits: int) -> rank.Run:
    return rank.Run(case, seed, "paper", seconds,
                    {("sampler.alpha", LABELS[int(k[1:])]): v for k, v in hits.items()})


def test_the_greedy_set_reaches_what_all_runs_reach():
    runs = [_run("a", 1, 10, b0=5, b1=5), _run("b", 1, 1, b1=5), _run("c", 1, 5, b2=5),
            _run("d", 1, 3, b0=3), _run("e", 1, 3, b0=2, b3=1)]
    # b0 at goal alone in a; d + e together as well; b3 never (1 < 5)
    every = rank.reached(runs)
    assert every == {("sampler.alpha", LABELS[i]) for i in (0, 1, 2)}
    chosen = rank.greedy_set(runs)
    assert rank.reached(chosen) == every
    assert [r.case for r in chosen] == ["a", "c"]
    unique = rank.unique_contribution(runs)
    assert unique["c seed 1 (paper)"] == {("sampler.alpha", LABELS[2])}
    assert unique["a seed 1 (paper)"] == set()  # b0 by d + e, b1 by b
    assert unique["b seed 1 (paper)"] == set()


def test_a_goal_reached_only_by_hits_summed_over_runs():
    runs = [_run("d", 1, 3, b0=3), _run("e", 1, 3, b0=2)]
    assert rank.reached(runs) == {("sampler.alpha", LABELS[0])}
    assert len(rank.greedy_set(runs)) == 2
    assert rank.unique_contribution(runs)["d seed 1 (paper)"] == {("sampler.alpha", LABELS[0])}


def test_rank_writes_the_quick_plan_the_regression_runs(tmp_path, capsys):
    rows = []
    for seed, hits in ((1, 100), (2, 0)):
        path = tmp_path / f"smoke-{seed}.yml"
        path.write_text(yaml.safe_dump({p.name: {"bins:_hits": {str(label): hits
                                                                for label in p.labels}}
                                        for p in ALL_POINTS.values()}))
        rows.append({"case": "SmokeTest-top-verilator-none-always", "seed": seed,
                     "config": "paper", "passed": True, "seconds": 2.0,
                     "coverage_file": str(path)})
    (tmp_path / "regression.json").write_text(json.dumps({"runs": rows}))
    assert rank.main(["--out", str(tmp_path)]) == 0
    assert "minimal set (greedy): 1 of 2 runs" in capsys.readouterr().out
    (plan,) = regression.quick_plan(tmp_path / rank.RANK_FILE)
    (case, simulator, seed), = plan[0]
    assert (case.name(simulator), seed, plan[1]) == ("SmokeTest-top-verilator-none-always", 1,
                                                     ("paper",))


def test_rank_without_a_regression_is_exit_2(tmp_path, capsys):
    assert rank.main(["--out", str(tmp_path)]) == 2
    assert "run a regression first" in capsys.readouterr().err


def test_a_quick_plan_naming_no_case_is_refused(tmp_path):
    path = tmp_path / rank.RANK_FILE
    path.write_text(json.dumps({"runs": [{"case": "NoSuchTest", "seed": 1, "rtl": "paper"}]}))
    with pytest.raises(regression.PlanError, match="NoSuchTest"):
        regression.quick_plan(path)


@pytest.mark.parametrize("text", ["not json", '{"plan": []}', "[1, 2]"])
def test_a_malformed_quick_plan_is_refused(tmp_path, text):
    path = tmp_path / rank.RANK_FILE
    path.write_text(text)
    with pytest.raises(regression.PlanError, match="is not a ranking's plan"):
        regression.quick_plan(path)
