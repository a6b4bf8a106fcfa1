"""Quiet by default: the planner's expected outcomes are logged (shown with -v), never warned."""

import logging
import subprocess
import sys
import warnings

from baxter2048 import control

STOPPED = "iLQR stopped without converging (regularization_max); the plan is the best trajectory found"


class _Planner:  # stands in for the C++ planner: a plan that stopped short, as real solves sometimes do
    def plan(self, direction):
        return type("Plan", (), {"warnings": [STOPPED]})()


def test_a_plan_that_stopped_short_is_logged_at_info_not_warned(caplog):
    controller = object.__new__(control.SwipeController)
    controller._planner = _Planner()
    with warnings.catch_warnings(), caplog.at_level(logging.INFO, logger="baxter2048.control"):
        warnings.simplefilter("error")  # any warning fails the test
        plan = controller.plan("up")
    assert plan.warnings == [STOPPED]
    assert [(r.levelno, r.getMessage()) for r in caplog.records] == [(logging.INFO, f"swipe up: {STOPPED}")]


def test_the_cli_shows_info_only_with_v():
    code = ("import logging, sys; from baxter2048 import cli; cli.configure_logging(int(sys.argv[1])); "
            "logging.getLogger('baxter2048.control').info('swipe up: stopped'); "
            "logging.getLogger('baxter2048.x').warning('a real problem')")
    quiet, verbose = (subprocess.run([sys.executable, "-c", code, v], capture_output=True, text=True, check=True).stderr
                      for v in ("0", "1"))
    assert "stopped" not in quiet and "a real problem" in quiet
    assert "INFO baxter2048.control: swipe up: stopped" in verbose
