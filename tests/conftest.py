"""Test-wide settings.

In CI (environment variable CI set, as `.ci/run` runs) hypothesis draws the same
examples every run (``derandomize``), so a landing is decided by the code, not by
the luck of a draw; locally the draws stay random to keep finding new cases.
"""

import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture
def one_line_error(capsys):
    """``check(*words)``: stderr is one ``railstab: error:`` line (no traceback) containing each word."""

    def check(*words):
        err = capsys.readouterr().err
        assert err.startswith("railstab: error:") and "Traceback" not in err, err
        assert len(err.strip().splitlines()) == 1, err
        for word in words:
            assert word in err, err
        return err

    return check
