"""Options shared by the test suite (the random seed, the number of beats per RTL bench), the
figures block printed at the end, and the results the tests record for the report (every
test's outcome in build/results/pytest.json, each recorded result beside it)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

import pytest

from sampler_uvm.reports import results


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("sampler")
    group.addoption("--sampler-seed", type=int, default=1,
                    help="seed of every random stimulus (printed in the header and failures)")
    group.addoption("--sampler-count", type=int, default=10_000,
                    help="random beats per RTL bench, corners come on top")
    group.addoption("--sampler-waves", action="store_true",
                    help="record waves (FST, or VCD without liblz4-dev) in each run folder")
    group.addoption("--sampler-fault", metavar="NAME",
                    help="only the proofs of one fault of the fault build (marked fault(NAME)): "
                         "what the mutation session runs for a fault of its catalogue")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Icarus runs first (the slowest simulator, 15x Verilator on the top): started early, they end
    before the short tests do, so the pytest-xdist workers finish together. With --sampler-fault,
    only the proofs of that fault are kept."""
    items.sort(key=lambda item: "icarus" not in item.nodeid)
    fault = config.getoption("--sampler-fault")
    if fault is None:
        return
    from sampler_uvm.flow import catalogue

    known = catalogue.faults()
    if fault not in known:
        raise pytest.UsageError(f"--sampler-fault {fault!r} is not a fault of the fault build; "
                                f"valid: {', '.join(known)}")
    keep = [item for item in items
            if any(mark.args == (fault,) for mark in item.iter_markers("fault"))]
    config.hook.pytest_deselected(items=[item for item in items if item not in keep])
    items[:] = keep


# where each test file's slow tests run when the gate (-m "not slow") leaves them out
SLOW_SESSIONS = {"test_accuracy.py": "exhaustive", "test_distributed.py": "distributed",
                 "test_formal.py": "formal", "test_rtl.py": "rtl",
                 "test_stability.py": "stability", "test_scrambles.py": "stability",
                 "test_support.py": "stability", "test_env.py": "regression"}
_LEFT_OUT: list[str] = []


def pytest_deselected(items: list[pytest.Item]) -> None:
    """Remember the slow tests a marker expression left out, for the summary."""
    _LEFT_OUT.extend(item.nodeid for item in items if item.get_closest_marker("slow"))


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error) -> None:
    """The slow tests a pytest-xdist worker left out (each worker collects for itself)."""
    known = set(_LEFT_OUT)
    _LEFT_OUT.extend(nodeid for nodeid in getattr(node, "workeroutput", {}).get("left_out", [])
                     if nodeid not in known)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """Every test's report carries the command that reproduces it, as captured output: pytest
    prints it beside a failure, and the JUnit file (the gate's build/junit/gate.xml) holds it in
    the case's system-out."""
    if call.when == "call":
        seed = item.config.getoption("--sampler-seed")
        item.add_report_section("call", "stdout", f"reproduce: python -m pytest "
                                f"'{item.nodeid}' --sampler-seed {seed}\n")
    yield


def pytest_report_header(config: pytest.Config) -> str:
    return (f"sampler: seed {config.getoption('--sampler-seed')}, "
            f"{config.getoption('--sampler-count')} beats per RTL bench")


@pytest.fixture(scope="session")
def sampler_seed(request: pytest.FixtureRequest) -> int:
    return request.config.getoption("--sampler-seed")


@pytest.fixture(scope="session")
def sampler_waves(request: pytest.FixtureRequest) -> bool:
    return request.config.getoption("--sampler-waves")


@pytest.fixture(scope="session")
def sampler_count(request: pytest.FixtureRequest) -> int:
    return request.config.getoption("--sampler-count")


_FIGURES: list[str] = []
FIGURE = "figure"  # a report section of a test: one measured figure (a section, not a user
# property: the JUnit schema the gate's file follows has no properties on a case)
FIGURE_SECTION = f"Captured {FIGURE} call"


class Figures:
    """figures.append(line): a measured figure, carried in the test's report (so it reaches the
    controlling process from a pytest-xdist worker) and printed at the end of the run."""

    def __init__(self, node: pytest.Item):
        self._node = node

    def append(self, line: str) -> None:
        self._node.add_report_section("call", FIGURE, line)


@pytest.fixture
def figures(request: pytest.FixtureRequest) -> Figures:
    """Measured figures a test reports beside its bound; printed at the end of the run."""
    return Figures(request.node)


def pytest_terminal_summary(terminalreporter) -> None:
    if _LEFT_OUT:
        by_file: dict[str, int] = {}
        for nodeid in _LEFT_OUT:
            by_file[nodeid.split("::")[0]] = by_file.get(nodeid.split("::")[0], 0) + 1
        terminalreporter.section("left out of this run (slow), and where they run")
        for file, count in sorted(by_file.items()):
            session = SLOW_SESSIONS.get(file.rsplit("/", 1)[-1])
            terminalreporter.write_line(
                f"{file}: {count} slow tests, run by "
                + (f"nox -s {session}" if session else "no session: add one to SLOW_SESSIONS"))
    if _FIGURES:
        terminalreporter.section("measured figures (bound beside measurement)")
        for line in _FIGURES:
            terminalreporter.write_line(line)


@pytest.fixture
def record(request: pytest.FixtureRequest, sampler_seed: int) -> Callable[..., None]:
    """record(name, **data): keep a result for the report, with the test, its seed and the
    command that reproduces it."""
    node = request.node.nodeid

    def write(name: str, **data: Any) -> None:
        results.write(name, {"test": node, "seed": sampler_seed,
                             "reproduce": f"python -m pytest '{node}' --sampler-seed "
                                          f"{sampler_seed}", **data})

    return write


_OUTCOMES: dict[str, dict[str, Any]] = {}
IN_WORKER = "PYTEST_XDIST_WORKER" in os.environ  # the controlling process writes the outcomes


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Collects outcomes and figures in the controlling process (a pytest-xdist worker's reports
    arrive there too)."""
    if IN_WORKER:
        return
    if report.when == "call":
        _FIGURES.extend(text for name, text in report.sections if name == FIGURE_SECTION)
    if report.when == "call" or report.outcome != "passed":
        entry = _OUTCOMES.setdefault(report.nodeid, {"outcome": "passed", "seconds": 0.0})
        entry["seconds"] = round(entry["seconds"] + report.duration, 2)
        if report.outcome != "passed":
            entry["outcome"] = report.outcome
            entry["message"] = str(report.longrepr)[-2000:]


def pytest_sessionfinish(session: pytest.Session) -> None:
    if hasattr(session.config, "workeroutput"):  # a worker: its deselected slow tests
        session.config.workeroutput["left_out"] = _LEFT_OUT
    if _OUTCOMES:
        seed = session.config.getoption("--sampler-seed")
        results.write(results.OUTCOMES, {"seed": seed, "finished": time.strftime(
            "%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "tests": _OUTCOMES})
