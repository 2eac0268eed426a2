"""Collaborators' recordings: the CSV folder format, its validation and its round trip."""

from __future__ import annotations

import gzip
import warnings

import numpy as np
import pytest
import yaml

from cracklib.pipeline import io, paths
from cracklib.types import CHANNELS, Recording


def make_recordings(n=3, rate=400.0, with_pose=True):
    rng = np.random.default_rng(0)
    out = []
    for k in range(n):
        t = np.arange(50) / rate
        chans = {c: np.rint(500 + 10 * rng.standard_normal(50)) for c in CHANNELS}
        pose = (
            np.column_stack([t * 0.005, np.zeros(50), np.full(50, 0.004)]) if with_pose else None
        )
        meta = {"acquisition_id": f"scan-{k}", "label": "crack" if k % 2 else "no_crack",
                "setup": "my-rig", "speed_m_s": 0.005, "exploration": "e0",
                "truth": {"width_m": 0.002}}  # fmt: skip
        out.append(Recording(t, chans, meta, pose))
    return out


@pytest.fixture
def folder(tmp_path):
    io.write_recordings(tmp_path / "recs", make_recordings(), compress=False,
                        explorations={"e0": {"true_branches": 2}})  # fmt: skip
    return tmp_path / "recs"


def edit_csv(path, line, new):
    lines = path.read_text().splitlines()
    lines[line - 1] = new
    path.write_text("\n".join(lines) + "\n")


def edit_meta(folder, fn):
    doc = yaml.safe_load((folder / "metadata.yaml").read_text())
    fn(doc)
    (folder / "metadata.yaml").write_text(yaml.safe_dump(doc))


def test_round_trip(folder):
    recs = io.load_recordings(folder)
    orig = make_recordings()
    assert [r.name for r in recs] == [r.name for r in orig]
    for a, b in zip(recs, orig, strict=True):
        np.testing.assert_allclose(a.t_s, b.t_s, atol=1e-6)
        for c in CHANNELS:
            np.testing.assert_array_equal(a.channels[c], b.channels[c])
        np.testing.assert_allclose(a.pose_m, b.pose_m, atol=1e-7)
        assert a.meta["label"] == b.meta["label"] and a.meta["truth"] == {"width_m": 0.002}
        assert a.sample_rate_hz == pytest.approx(400.0) and a.meta["true_branches"] == 2
        assert a.meta["source_file"] == f"{a.name}.csv"


def test_gzip_and_ms_and_defaults(tmp_path):
    io.write_recordings(tmp_path, make_recordings(2, with_pose=False))  # gzipped
    assert (tmp_path / "scan-0.csv.gz").is_file()
    assert len(io.load_recordings(tmp_path)) == 2
    # A hand-made folder: milliseconds, folder-wide defaults, no pose.
    rows = "t,D1,D2,D3,P\n" + "".join(f"{2.5 * i},1,2,3,{4 + i}\n" for i in range(20))
    (tmp_path / "mine.csv").write_text(rows)
    (tmp_path / "metadata.yaml").write_text(
        "sample_rate_hz: 400\ntime_unit: ms\nsetup: lab\nrecordings:\n  - file: mine.csv\n"
    )
    (rec,) = io.load_recordings(tmp_path)
    assert rec.name == "mine" and rec.meta["setup"] == "lab" and rec.pose_m is None
    np.testing.assert_allclose(rec.t_s[:2], [0.0, 0.0025])
    assert rec.label is None


def test_the_sample_folder_loads():
    # One emulated panda scan has its D2 at the 10-bit ADC's rail (1023) for 464 samples: said.
    with pytest.warns(io.RecordingWarning, match=r"1 of 40 .* clipped .*D2 at its maximum 1023"):
        recs = io.load_recordings(paths.SAMPLES / "recordings")
    assert {r.meta["setup"] for r in recs} == {"panda", "rig2020"}
    assert {r.label for r in recs} == {"crack", "no_crack"}
    assert all(r.check() is r for r in recs)


@pytest.mark.parametrize(
    ("line", "new", "message"),
    [
        (1, "t,D1,D2,P,x,y,z", r"scan-0.csv: missing column\(s\) D3; the header has t, D1"),
        (1, "t,D1,D2,D3,P,x,y", r"the pose needs all of x, y, z"),
        (5, "0.01,1,2,,4,0,0,0", r"scan-0.csv, line 5 \(data row 4\): column 'D3' is empty"),
        (5, "0.01,1,2,nan,4,0,0,0", r"line 5 \(data row 4\): column 'D3' is empty or NaN"),
        (7, "0.015,1,2,abc,4,0,0,0", r"line 7 \(data row 6\): column 'D3' holds 'abc'"),
        (4, "0.0,1,2,3,4,0,0,0", r"line 4 \(data row 3\): time 0.0 does not come after 0.0025"),
    ],
)
def test_csv_errors_name_file_and_line(folder, line, new, message):
    edit_csv(folder / "scan-0.csv", line, new)
    with pytest.raises(ValueError, match=message):
        io.load_recordings(folder)


def test_wrong_rate(folder):
    edit_meta(folder, lambda d: d.update(sample_rate_hz=200))
    with pytest.raises(ValueError, match=r"scan-0.csv: the t column runs at 400.0 Hz .* 200"):
        io.load_recordings(folder)
    assert io.load_recordings(folder, rate_tolerance=1.5)


@pytest.mark.parametrize(
    ("fn", "error", "message"),
    [
        (lambda d: d.pop("sample_rate_hz"), ValueError, "missing the required key"),
        (lambda d: d.update(sample_rate_hz=-4), ValueError, "'sample_rate_hz' must be a positive"),
        (lambda d: d.update(time_unit="min"), ValueError, "'time_unit' must be 's' or 'ms'"),
        (lambda d: d.update(recordings=[]), ValueError, "'recordings' must be a non-empty list"),
        (lambda d: d["recordings"][1].update(label="Crack"), ValueError,
         r"recordings\[1\]: 'label' must be one of crack, no_crack"),
        (lambda d: d["recordings"].append(dict(d["recordings"][0])), ValueError,
         "is listed twice"),
        (lambda d: d["recordings"][2].update(file="gone.csv"), FileNotFoundError,
         r"recordings\[2\]: file not found: .*gone.csv"),
        (lambda d: d["recordings"][0].pop("file"), ValueError, r"recordings\[0\]: each entry"),
    ],
)  # fmt: skip
def test_metadata_errors(folder, fn, error, message):
    edit_meta(folder, fn)
    with pytest.raises(error, match=message):
        io.load_recordings(folder)


def test_missing_folder_or_metadata(tmp_path):
    with pytest.raises(FileNotFoundError, match="recordings folder not found"):
        io.load_recordings(tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match="no metadata file"):
        io.load_recordings(tmp_path)
    (tmp_path / "metadata.yaml").write_text("a: [1, 2\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        io.load_recordings(tmp_path)


def test_corrupt_gzip(tmp_path):
    io.write_recordings(tmp_path, make_recordings(1))
    (tmp_path / "scan-0.csv.gz").write_bytes(gzip.compress(b"t,D1\n")[:10])
    with pytest.raises(ValueError, match="scan-0.csv.gz: not a readable CSV"):
        io.load_recordings(tmp_path)


def test_write_recordings_errors(tmp_path):
    with pytest.raises(ValueError, match="'recordings' is empty"):
        io.write_recordings(tmp_path, [])
    a, b = make_recordings(2)
    b2 = Recording(b.t_s * 2, b.channels, b.meta)
    with pytest.raises(ValueError, match="share one sample rate"):
        io.write_recordings(tmp_path, [a, b2])


def write_one(folder, t, meta="", values=None):
    """A one-file folder: time column ``t`` (as written), channels ``values`` (N, 4)."""
    folder.mkdir(exist_ok=True)
    values = np.tile([500, 510, 520, 530], (len(t), 1)) if values is None else values
    rows = "".join(f"{ti},{','.join(str(v) for v in row)}\n"
                   for ti, row in zip(t, values, strict=True))  # fmt: skip
    (folder / "a.csv").write_text("t,D1,D2,D3,P\n" + rows)
    (folder / "metadata.yaml").write_text(
        f"sample_rate_hz: 400\n{meta}recordings:\n  - file: a.csv\n"
    )
    return folder


def test_integer_millisecond_stamps(tmp_path):
    """A logger writing integer ms at 400 Hz steps 2, 3, 2, 3 ms: its median says 500 Hz."""
    t = np.floor(np.arange(400) * 2.5).astype(int)
    assert np.median(np.diff(t)) != 2.5
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (rec,) = io.load_recordings(write_one(tmp_path / "f", t, "time_unit: ms\n"))
    assert rec.sample_rate_hz == 400.0
    bare = Recording(rec.t_s, rec.channels, {"acquisition_id": "x"})  # no stated rate
    assert bare.sample_rate_hz == pytest.approx(400.0, rel=1e-3)
    # The same stamps at 500 Hz stated: refused, naming the measured rate.
    (tmp_path / "f" / "metadata.yaml").write_text(
        "sample_rate_hz: 500\ntime_unit: ms\nrecordings:\n  - file: a.csv\n"
    )
    with pytest.raises(ValueError, match=r"a.csv: the t column runs at 400.\d Hz"):
        io.load_recordings(tmp_path / "f")


def test_a_dropout_is_said(tmp_path):
    t = np.arange(1200) / 400
    t = np.concatenate([t[:400], t[800:]])  # 1 s without samples in the middle
    with pytest.warns(io.RecordingWarning, match=r"1 of 1 recordings have gaps .* 1 gap\(s\), "
                      r"1 s in all; the longest, 1 s, ends at line 402"):  # fmt: skip
        (rec,) = io.load_recordings(write_one(tmp_path / "f", t))
    assert rec.n_samples == 800  # loaded as it is, not filled in


def test_jitter_is_not_a_gap(tmp_path):
    """The emulator's (and an Arduino's) sample times jitter by up to 0.45 periods."""
    rng = np.random.default_rng(1)
    t = (np.arange(400) + rng.uniform(-0.45, 0.45, 400)) / 400
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        io.load_recordings(write_one(tmp_path / "f", np.round(t, 6)))


def test_a_clipped_channel_is_said(tmp_path):
    values = np.tile([500, 510, 520, 530], (200, 1))
    values[:, 0] += np.arange(200) % 7
    values[50:80, 0] = 1023
    with pytest.warns(io.RecordingWarning, match=r"clipped .*a.csv: D1 at its maximum 1023 for "
                      r"30 samples \(30 in a row\)"):  # fmt: skip
        io.load_recordings(write_one(tmp_path / "f", np.arange(200) / 400, values=values))


def test_too_short_and_unknown_units(tmp_path):
    with pytest.raises(ValueError, match=r"a.csv: 3 data rows span 0.005 s; the feature "
                       r"pipeline .* needs at least 0.01875 s"):  # fmt: skip
        io.load_recordings(write_one(tmp_path / "f", np.arange(3) / 400))
    with pytest.raises(ValueError, match=r"recordings\[0\]: 'units' must be one of adc_counts, "
                       r"volts \(or absent\), got 'millivolts'"):  # fmt: skip
        io.load_recordings(write_one(tmp_path / "g", np.arange(40) / 400, "units: millivolts\n"))
    assert io.load_recordings(write_one(tmp_path / "h", np.arange(40) / 400, "units: volts\n"))
