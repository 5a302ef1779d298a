"""The numbered usage examples (examples/python/NN_*.py) run and say what they should."""
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = sorted((pathlib.Path(__file__).parent.parent / "examples" / "python").glob("[0-9][0-9]_*.py"))


def test_the_examples_are_numbered_from_01():
    assert [p.name[:2] for p in EXAMPLES] == [f"{k:02d}" for k in range(1, len(EXAMPLES) + 1)]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path):
    out = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    # every plan an example shows is verified, except the paper method's and the hand-made cubic
    lines = [l for l in out.stdout.splitlines() if "verified" in l or "honoured" in l]
    assert lines, out.stdout
    for line in lines:
        expect_fail = "paper method" in line or "hand-written" in line
        assert ("False" in line) == expect_fail, line
