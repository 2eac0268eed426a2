"""pipeline.io.read_palermo2020: the authors' 2020 recordings; clear errors for other files."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import savemat

from cracklib.pipeline import io, paths


@pytest.fixture(scope="module")
def real():
    return io.read_palermo2020()


def fake(n_slides=2, per_slide=800, stype=1, rep=4):
    """A recording in the authors' layout: x, D1-D3, P, direction, slide, type, repetition."""
    rows = []
    for s in range(1, n_slides + 1):
        half = per_slide // 2
        x = np.concatenate([np.linspace(11, 27, half), np.linspace(27, 11, per_slide - half)])
        d = np.r_[np.zeros(half), np.ones(per_slide - half)]
        block = np.column_stack([x, np.full(per_slide, 650), np.full(per_slide, 430),
                                 np.full(per_slide, 700), np.full(per_slide, 520), d,
                                 np.full(per_slide, s), np.full(per_slide, stype),
                                 np.full(per_slide, rep)])  # fmt: skip
        rows.append(block)
    rows.append(
        rows[-1][:1] * [1, 1, 1, 1, 1, 1, 0, 1, 1] + [0, 0, 0, 0, 0, 0, n_slides + 1, 0, 0]
    )
    return np.vstack(rows).astype(float)


def test_shipped_recordings(real):
    assert len(real) == 144  # 4 surfaces x 3 repetitions x 12 full slides
    kinds = {}
    for r in real:
        kinds.setdefault(r.meta["surface_kind"], set()).add(r.meta["repetition"])
    assert kinds == {k: {1, 2, 3} for k in ("flat", "crack", "bump", "wavy")}
    labels = {r.meta["surface_kind"]: r.label for r in real}
    assert labels == {"flat": "no_crack", "crack": "crack", "bump": "no_crack", "wavy": "no_crack"}
    for r in real:
        r.check()
        assert r.sample_rate_hz == 400.0 and r.meta["setup"] == "rig2020"
        assert r.t_s[0] == 0.0 and np.allclose(np.diff(r.t_s), 1 / 400)
        # x in metres: a 16 mm stroke out and back; the turn is where x peaks.
        x = r.pose_m[:, 0]
        assert 0.0155 < np.ptp(x) < 0.0165 and 0.009 < x.min() < 0.013
        assert abs(int(np.argmax(x)) - r.meta["turn_index"]) < 0.1 * r.n_samples
        assert 6.5 < r.duration_s < 7.6
        assert 0.004 < r.meta["speed_m_s"] < 0.005
    assert len({r.name for r in real}) == len(real)


def test_the_crack_is_seen(real):
    # P dips by about half over the crack, not over the flat print: the data are what they say.
    def dip(kind):
        return np.median([1 - np.percentile(r.channels["P"], 2) / np.median(r.channels["P"])
                          for r in real if r.meta["surface_kind"] == kind])  # fmt: skip

    assert dip("crack") > 0.4 > 0.1 > dip("flat")


def test_one_file_and_a_folder(tmp_path):
    savemat(tmp_path / "crack_crack_complete_4.mat", {"synchronized_data": fake()})
    one = io.read_palermo2020(tmp_path / "crack_crack_complete_4.mat")
    assert [r.meta["slide"] for r in one] == [1, 2]  # the one-sample last slide is dropped
    assert one[0].meta["repetition"] == 4 and one[0].label == "crack"
    assert one[0].channels["P"].tolist()[:2] == [520.0, 520.0]
    assert len(io.read_palermo2020(tmp_path, min_slide_s=0.0)) == 3


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ({"other": np.zeros((5, 9))}, "no variable 'synchronized_data'"),
        (
            {"synchronized_data": np.zeros((5, 7))},
            r"must be an \(N, 9\) array .* got shape \(5, 7\)",
        ),
        ({"synchronized_data": fake(stype=5)}, r"column 'type' holds \[5.0\]"),
        ({"synchronized_data": fake() * [1, 1, 1, 1, 1, 3, 1, 1, 1]}, "column 'direction' holds"),
        ({"synchronized_data": np.where(np.arange(9) == 4, np.nan, fake())}, "'P' is not finite"),
    ],
)
def test_bad_files_name_the_file(tmp_path, content, match):
    path = tmp_path / "bad.mat"
    savemat(path, content)
    with pytest.raises(ValueError, match=match) as err:
        io.read_palermo2020(path)
    assert "bad.mat" in str(err.value)


def test_not_a_mat_file_and_mixed_files(tmp_path):
    (tmp_path / "notes.mat").write_text("not a MATLAB file")
    with pytest.raises(ValueError, match="notes.mat: not a readable MATLAB file"):
        io.read_palermo2020(tmp_path)
    (tmp_path / "notes.mat").unlink()
    mixed = fake()
    mixed[:10, 7] = 0
    savemat(tmp_path / "mixed.mat", {"synchronized_data": mixed})
    with pytest.raises(ValueError, match="column 'type' changes within the file"):
        io.read_palermo2020(tmp_path)
    savemat(tmp_path / "mixed.mat", {"synchronized_data": fake()})
    savemat(tmp_path / "copy.mat", {"synchronized_data": fake()})
    with pytest.raises(ValueError, match="surface type 1, repetition 4 is also in"):
        io.read_palermo2020(tmp_path)


def test_missing_folder_or_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="2020 recordings not found"):
        io.read_palermo2020(tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match="no .mat files"):
        io.read_palermo2020(tmp_path)
    with pytest.raises(ValueError, match="'min_slide_s' must be"):
        io.read_palermo2020(paths.SAMPLES / "palermo2020", min_slide_s=-1)
