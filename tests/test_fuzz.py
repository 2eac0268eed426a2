"""Fuzzing a collaborator's inputs: a named error or a correct result, never anything else.

Recordings folders and images are corrupted the ways real ones are (column order and case,
separators, encodings, truncation, NaN, gaps, repeated or reversed times, absurd rates, huge
values, empty files, missing metadata keys; image dtypes, ranges, channels and sizes). The
property: the loader either raises ``ValueError`` / ``FileNotFoundError`` naming the file
(or ``TypeError`` / ``ValueError`` naming the image parameter), or returns exactly what the
file holds, saying with a warning what is suspicious. A silent wrong answer fails.

CI tries ``FOLDER_EXAMPLES`` corrupted folders and ``IMAGE_EXAMPLES`` images per test
(derandomised: the same cases on every run).
"""

from __future__ import annotations

import gzip
import warnings

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cracklib import vision
from cracklib.pipeline import io

FOLDER_EXAMPLES = 120
IMAGE_EXAMPLES = 120
CHANNELS = ("D1", "D2", "D3", "P")
RATE = 400.0

fuzz = settings(max_examples=FOLDER_EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])  # fmt: skip

# Corruptions that keep the data: the load must give it back exactly (or a named error).
KEEPS = ("none", "column_order", "header_spaces", "extra_column", "bom", "crlf", "gzip",
         "no_final_newline", "huge_values", "ms_integer_stamps", "gap")  # fmt: skip
# Corruptions that make the file wrong: the load must refuse it, naming the file.
BREAKS = ("separator", "header_case", "utf16", "truncate_mid_row", "nan", "text_value",
          "duplicate_time", "reverse_time", "empty_file", "header_only", "absurd_rate",
          "missing_rate", "missing_file_key", "missing_column", "inf_value", "few_rows",
          "bad_units", "bad_label")  # fmt: skip


def _clean(n: int, rng: np.random.Generator):
    t = np.arange(n) / RATE
    values = np.rint(500 + 40 * rng.standard_normal((n, 4)))
    return t, values


def _csv(t, values, *, columns=("t", *CHANNELS), sep=",", fmt="{:.6f}", newline="\n"):
    lines = [sep.join(columns)]
    for ti, row in zip(t, values, strict=True):
        lines.append(sep.join([fmt.format(ti), *(repr(float(v)) for v in row)]))
    return newline.join(lines) + newline


def _build(folder, corruption: str, n: int, rng):
    """Write a one-file folder with ``corruption``; return what a correct load gives."""
    folder.mkdir()
    t, values = _clean(n, rng)
    meta = {"sample_rate_hz": RATE, "recordings": [{"file": "a.csv", "label": "crack"}]}
    name, text, raw = "a.csv", None, None
    if corruption in ("none", "gzip", "huge_values") or corruption in BREAKS:
        if corruption == "huge_values":
            values = values * 1e300
        text = _csv(t, values)
    if corruption == "column_order":
        order = [4, 2, 0, 3, 1]
        cols = np.array(["t", *CHANNELS])[order]
        data = np.column_stack([t, values])[:, order]
        lines = [",".join(cols)] + [",".join(f"{v:.6f}" for v in row) for row in data]
        text = "\n".join(lines) + "\n"
    elif corruption == "header_spaces":
        text = _csv(t, values, columns=(" t", "D1 ", " D2", "D3", "P "))
    elif corruption == "extra_column":
        text = _csv(t, np.column_stack([values, np.zeros(n)]), columns=("t", *CHANNELS, "temp"))
    elif corruption == "bom":
        raw = b"\xef\xbb\xbf" + _csv(t, values).encode()
    elif corruption == "crlf":
        text = _csv(t, values, newline="\r\n")
    elif corruption == "no_final_newline":
        text = _csv(t, values).rstrip("\n")
    elif corruption == "ms_integer_stamps":
        meta["time_unit"] = "ms"
        stamps = np.floor(np.arange(n) * 2.5)
        text = _csv(stamps, values, fmt="{:.0f}")
        t = stamps / 1000.0
    elif corruption == "gap":
        keep = np.r_[0 : n // 3, 2 * (n // 3) : n]  # a third of the file missing
        t, values = t[keep], values[keep]
        text = _csv(t, values)
    elif corruption == "separator":
        text = _csv(t, values, sep=";")
    elif corruption == "header_case":
        text = _csv(t, values, columns=("T", "d1", "d2", "d3", "p"))
    elif corruption == "utf16":
        raw = text.encode("utf-16")
    elif corruption == "truncate_mid_row":
        text = text[: text.rfind(",") + 1]  # the last row loses its last value
    elif corruption == "nan":
        lines = text.splitlines()
        k = 1 + int(rng.integers(n))
        lines[k] = ",".join(lines[k].split(",")[:2] + ["nan"] + lines[k].split(",")[3:])
        text = "\n".join(lines) + "\n"
    elif corruption == "text_value":
        lines = text.splitlines()
        lines[n // 2] = lines[n // 2].replace(",", ",n/a,", 1).replace(",n/a,", ",n/a", 1)
        text = "\n".join(lines) + "\n"
    elif corruption == "inf_value":
        lines = text.splitlines()
        lines[2] = lines[2].rsplit(",", 1)[0] + ",inf"
        text = "\n".join(lines) + "\n"
    elif corruption == "duplicate_time":
        lines = text.splitlines()
        k = 2 + int(rng.integers(n - 2))
        lines[k] = lines[k - 1]
        text = "\n".join(lines) + "\n"
    elif corruption == "reverse_time":
        lines = text.splitlines()
        text = "\n".join([lines[0], *lines[:0:-1]]) + "\n"
    elif corruption == "empty_file":
        text = ""
    elif corruption == "header_only":
        text = text.splitlines()[0] + "\n"
    elif corruption == "absurd_rate":
        meta["sample_rate_hz"] = float(rng.choice([1e-3, 4.0, 4e6, 1e12]))
    elif corruption == "missing_rate":
        del meta["sample_rate_hz"]
    elif corruption == "missing_file_key":
        meta["recordings"] = [{"name": "a.csv"}]
    elif corruption == "missing_column":
        text = _csv(t, values[:, :3], columns=("t", "D1", "D2", "D3"))
    elif corruption == "few_rows":
        text = _csv(t[:5], values[:5])
    elif corruption == "bad_units":
        meta["units"] = "millivolts"
    elif corruption == "bad_label":
        meta["recordings"][0]["label"] = "yes"
    if corruption == "gzip":
        name = "a.csv.gz"
        meta["recordings"][0]["file"] = name
        raw = gzip.compress(text.encode())
    path = folder / name
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_bytes(text.encode())
    (folder / "metadata.yaml").write_text(yaml.safe_dump(meta))
    return t, values


@fuzz
@given(corruption=st.sampled_from(KEEPS + BREAKS), n=st.integers(60, 400),
       seed=st.integers(0, 2**16))  # fmt: skip
def test_a_corrupted_folder_is_named_or_loaded_right(tmp_path_factory, corruption, n, seed):
    folder = tmp_path_factory.mktemp("fuzz") / "recs"
    t, values = _build(folder, corruption, n, np.random.default_rng(seed))
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        try:
            recs = io.load_recordings(folder)
        except (ValueError, FileNotFoundError) as exc:
            assert str(folder) in str(exc), f"{corruption}: an error that names no file: {exc}"
            assert corruption in BREAKS, f"{corruption}: a good file refused: {exc}"
            return
    assert corruption in KEEPS, f"{corruption}: a broken file loaded without an error"
    (rec,) = recs
    np.testing.assert_allclose(rec.t_s, t, rtol=0, atol=1e-9)
    for k, c in enumerate(CHANNELS):
        np.testing.assert_array_equal(rec.channels[c], values[:, k])
    kinds = {str(w.message) for w in said if issubclass(w.category, io.RecordingWarning)}
    if corruption == "gap":
        assert any("gaps in the t column" in m for m in kinds)
    elif corruption == "no_final_newline":
        assert any("no line end after their last line" in m for m in kinds)
    else:
        assert not kinds, f"{corruption}: a warning on a clean file: {kinds}"


# ---------------------------------------------------------------------------
# Images
# ---------------------------------------------------------------------------
def _bar(h, w):
    img = np.full((h, w), 200, np.uint8)
    img[h // 2 - 2 : h // 2 + 3, w // 8 : w - w // 8] = 40
    return img


@settings(max_examples=IMAGE_EXAMPLES, deadline=None, derandomize=True)
@given(
    h=st.integers(1, 70), w=st.integers(1, 90),
    form=st.sampled_from(["uint8", "uint16", "float01", "float255", "int64", "int64_16bit",
                          "bool", "negative", "rgb", "rgba", "two_channel", "complex", "nan"]),
    method=st.sampled_from(vision.METHODS),
)  # fmt: skip
def test_an_image_is_named_or_read_right(h, w, form, method):
    """Every dtype, range, channel count and size: a named error, or the uint8 image's answer."""
    base = _bar(max(h, 2), max(w, 2))[:h, :w]
    image = {
        "uint8": base,
        "uint16": base.astype(np.uint16) * 257,
        "float01": base / 255.0,
        "float255": base.astype(float),
        "int64": base.astype(np.int64),
        "int64_16bit": base.astype(np.int64) * 257,
        "bool": base > 100,
        "negative": base.astype(np.int16) - 300,
        "rgb": np.repeat(base[:, :, None], 3, axis=2),
        "rgba": np.repeat(base[:, :, None], 4, axis=2),
        "two_channel": np.repeat(base[:, :, None], 2, axis=2),
        "complex": base.astype(complex),
        "nan": np.where(base > 100, np.nan, 0.2),
    }[form]
    same_as_uint8 = form in ("uint8", "uint16", "float01", "int64", "rgb")
    try:
        graph = vision.analyse(image, method=method)
    except (ValueError, TypeError) as exc:
        assert "'image'" in str(exc), f"{form}: an error that names no parameter: {exc}"
        assert not same_as_uint8 or min(h, w) < 2, f"{form}: a good image refused: {exc}"
        return
    assert same_as_uint8, f"{form}: an image outside its dtype's convention was read"
    if min(h, w) >= 2:
        expected = vision.analyse(base, method=method)
        np.testing.assert_array_equal(graph.skeleton, expected.skeleton)


@pytest.mark.parametrize("corruption", KEEPS + BREAKS)
def test_every_corruption_is_exercised(tmp_path, corruption):
    """Each corruption once by name, so none hides behind the fuzzer's draws."""
    test_a_corrupted_folder_is_named_or_loaded_right.hypothesis.inner_test(
        tmp_path_factory=_Factory(tmp_path), corruption=corruption, n=200, seed=1
    )


class _Factory:
    def __init__(self, root):
        self.root, self.k = root, 0

    def mktemp(self, name):
        self.k += 1
        path = self.root / f"{name}{self.k}"
        path.mkdir()
        return path
