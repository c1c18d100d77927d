"""The gate's parallel run (nox -s ci: pytest-xdist, --dist loadgroup): the tests marked
xdist_group share one computed result per module (the environment's runs, the convergence
study, the Dask cluster), so each group must run on one worker. pytest-xdist hands a test's
group to its scheduler inside the test's node ID ('...@env_runs'); pytest 9.2 drops it without
a word (pytest-xdist#1386), and every shared result is then computed once per worker: the
environment's runs twice, 95 s of the gate on this machine."""

import pytest


def test_xdist_groups_reach_the_scheduler(request: pytest.FixtureRequest):
    if not getattr(request.config.option, "loadgroup", False):
        pytest.skip("checks the parallel gate's grouping: run under -n 2 --dist loadgroup "
                    "(nox -s ci)")
    marked = [item for item in request.session.items if item.get_closest_marker("xdist_group")]
    lost = [item.nodeid for item in marked if "@" not in item.nodeid]
    if not marked:
        pytest.skip("no test marked xdist_group is selected in this run")
    assert not lost, (
        f"--dist loadgroup does not group under pytest {pytest.__version__}: {len(lost)} of "
        f"{len(marked)} tests marked xdist_group have no group in their node ID (e.g. "
        f"{lost[0]}), so each worker computes their shared results again (pytest-xdist#1386); "
        f"install the test extra's pinned pytest: pip install -e '.[test]'; reproduce: "
        f"python -m pytest tests/test_parallel.py tests/test_env.py -n 2 --dist loadgroup")
