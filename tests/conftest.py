"""Shared pytest configuration: a bounded, deterministic hypothesis profile, and the record of
this session's test outcomes that the errata chapter reads."""

import contextlib
import json
import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "book",
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("book")


# ---- outcomes of this session, for the errata chapter
# A bare `python -m pytest` runs tests/ and then every chapter. book/08_errata.ipynb shows, per
# registry record, whether the record's test passed; instead of running those tests a second
# time in a subprocess, it reads the outcomes this session recorded. The session names the file
# in MESHFREE_LAB_OUTCOMES (inherited by the chapters' kernels); one JSON object per line.
OUTCOMES_VARIABLE = "MESHFREE_LAB_OUTCOMES"
# Under pytest-xdist each report reaches this hook twice, in the worker that ran the test and
# in the controller; only the controller writes, so that every outcome is recorded once.
_IN_WORKER = False


def pytest_configure(config):
    global _IN_WORKER
    if hasattr(config, "workerinput"):  # an xdist worker: the controller chose the file
        _IN_WORKER = True
        return
    import tempfile

    fd, path = tempfile.mkstemp(prefix="meshfree-lab-outcomes-", suffix=".jsonl")
    os.close(fd)
    os.environ[OUTCOMES_VARIABLE] = path
    config._meshfree_lab_outcomes = path


def pytest_unconfigure(config):
    path = getattr(config, "_meshfree_lab_outcomes", None)
    if path:
        os.environ.pop(OUTCOMES_VARIABLE, None)
        with contextlib.suppress(OSError):
            os.remove(path)


def pytest_runtest_logreport(report):
    path = os.environ.get(OUTCOMES_VARIABLE)
    if _IN_WORKER or not path or not (report.when == "call" or report.outcome != "passed"):
        return
    line = json.dumps({"nodeid": report.nodeid, "when": report.when, "outcome": report.outcome})
    with open(path, "a", encoding="utf-8") as f:  # appends are atomic for lines this short
        f.write(line + "\n")
