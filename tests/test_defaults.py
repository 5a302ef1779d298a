"""The safe default (issue 13, item 5) and the anytime option ``time_limit`` (item 4), through the
Python API and the CLI."""

import io
import subprocess
import sys
import time

import pytest

import ocqs
from ocqs._progress import elapsed
from test_cli import PUMA, run


@pytest.fixture(scope="module")
def puma():
    return ocqs.load_task(PUMA)


def test_plan_defaults_to_strict_constrained(puma):
    res = ocqs.plan(puma)
    assert (res.method, res.path) == ("strict", "constrained")
    assert res.verification.ok
    explicit = ocqs.plan(puma, method="strict", path="constrained")
    assert res.duration == explicit.duration
    # the paper's method is still there on request, and its verification says what it breaks
    paper = ocqs.plan(puma, method="paper", path="unconstrained")
    assert paper.method == "paper"


def test_plan_many_has_the_same_defaults(puma):
    [r] = ocqs.plan_many([puma])
    assert (r.method, r.path) == ("strict", "constrained")


def test_a_time_limit_already_past_returns_a_verified_plan_with_a_note(puma):
    res = ocqs.plan(puma, time_limit=1e-9)
    assert res.verification.ok
    assert any("time_limit" in n for n in res.notes), res.notes
    free = ocqs.plan(puma, time_limit=3600)
    assert not any("time_limit" in n for n in free.notes)
    assert free.duration == ocqs.plan(puma).duration  # a limit never reached changes nothing


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), "soon"])
def test_a_bad_time_limit_is_a_task_error_naming_it(puma, bad):
    with pytest.raises(ocqs.TaskError) as e:
        ocqs.plan(puma, time_limit=bad)
    assert e.value.field == "time_limit"


def test_cli_defaults_and_time_limit(tmp_path):
    out = tmp_path / "t.json"
    r = run("plan", PUMA, "--time-limit", "1e-9", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "strict" in r.stdout and "constrained" in r.stdout
    assert "time_limit" in r.stdout
    # the default verify path is the default plan path
    v = run("verify", out, PUMA)
    assert v.returncode == 0, v.stdout + v.stderr


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_shows_a_clock_only_past_its_delay_and_clears_it():
    s = _Tty()
    with elapsed("planning", stream=s, after=0.05, every=0.02):
        time.sleep(0.3)
    text = s.getvalue()
    assert "planning…" in text and " s" in text
    assert text.endswith("\r\033[K")
    quick = _Tty()
    with elapsed("planning", stream=quick, after=5.0):
        pass
    assert quick.getvalue() == ""
    silent = io.StringIO()  # not a terminal: nothing drawn
    with elapsed("planning", stream=silent, after=0.0, every=0.01):
        time.sleep(0.05)
    assert silent.getvalue() == ""


def test_binding_says_what_sets_each_segment(puma):
    res = ocqs.plan(puma)
    b = res.binding
    assert len(b) == len(puma.via_points) - 1
    assert [x.segment for x in b] == list(range(len(b)))
    assert all(x.quantity in ("velocity", "acceleration", "jerk", "torque") for x in b)
    assert all(0 < x.ratio <= 1 + 1e-9 for x in b)  # verified: nothing above its limit
    # a minimum-time plan has a limit reached in every segment it could otherwise shorten
    assert sum(x.ratio > 0.999 for x in b) >= len(b) - 1, b
    assert "binding per segment" in str(res)
    # played twice as slowly, every velocity ratio halves (acceleration a quarter, jerk an eighth)
    slow = ocqs.plan(puma, duration=2 * res.duration)
    assert all(x.ratio < 0.51 for x in slow.binding), slow.binding
