"""``to_pandas()`` without pandas says what to install, as the README's example promises."""

from __future__ import annotations

import sys

import pytest

from railstab.linear import linear_response
from railstab.params import WheelsetParams


def test_to_pandas_with_and_without_pandas(monkeypatch):
    response = linear_response(WheelsetParams(), speed=30.0, x0=[0.01, 0, 0, 0], duration=1.0)
    frame = response.to_pandas()
    assert list(frame.columns) == list(response.columns())
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas -> ImportError
    with pytest.raises(ImportError, match=r"pip install 'railstab\[data\]'"):
        response.to_pandas()
    assert set(response.columns()) == set(frame.columns)  # the arrays are there without pandas
