"""The shared validators of cracklib.check."""

from __future__ import annotations

import numpy as np
import pytest

from cracklib.check import NotAnIntegerError, check_int


@pytest.mark.parametrize("value", [3, np.int64(3), np.uint8(3), np.int32(3)])
def test_check_int_accepts_integers_and_gives_a_python_int(value):
    out = check_int("n", value, low=0, high=3)
    assert out == 3 and type(out) is int


@pytest.mark.parametrize(
    ("value", "kwargs", "match"),
    [
        (-1, {"low": 0}, r"^'n' must be an integer >= 0, got -1\.$"),
        (9, {"high": 8}, r"^'n' must be an integer <= 8, got 9\.$"),
        (0, {"low": 1, "high": 8}, r"^'n' must be an integer in \[1, 8\], got 0\.$"),
    ],
)
def test_check_int_range_errors_name_the_range(value, kwargs, match):
    with pytest.raises(ValueError, match=match) as info:
        check_int("n", value, **kwargs)
    assert not isinstance(info.value, TypeError)


@pytest.mark.parametrize("value", [True, False, 2.0, 2.5, None, "3", np.float64(2.0)])
def test_check_int_refuses_non_integers_as_type_and_value_error(value):
    with pytest.raises(NotAnIntegerError, match=r"^'n' must be an integer >= 1, got "):
        check_int("n", value, low=1)
    with pytest.raises(TypeError):
        check_int("n", value)
    with pytest.raises(ValueError):  # what the former local checks raised
        check_int("n", value)
