"""Grouping and picking recordings (by setup, one example per kind)."""

from __future__ import annotations

import numpy as np

__all__ = ["by_setup", "pick_examples"]


def by_setup(recordings, *, required=(), source: str = "the recordings") -> dict[str, list]:
    """Group recordings by ``meta['setup']``, checking that the required setups are there.

    Parameters
    ----------
    recordings : iterable of Recording
        A recording without a ``setup`` goes to ``'unknown'``.
    required : sequence of str
        Setups the caller needs (e.g. the training and the test setup).
    source : str
        What the recordings are, for the error message (a folder, ...).

    Returns
    -------
    dict of str to list of Recording
        In order of first appearance.

    Examples
    --------
    >>> from cracklib.types import Recording
    >>> t = np.arange(3) / 400
    >>> recs = [Recording(t, {"P": t}, {"acquisition_id": f"a{k}", "setup": s})
    ...         for k, s in enumerate(["lab", "field", "lab"])]
    >>> {k: len(v) for k, v in by_setup(recs, required=["lab"]).items()}
    {'lab': 2, 'field': 1}
    >>> by_setup(recs, required=["panda"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: the recordings have no recording of setup 'panda'; their setups are lab, field...
    """
    out: dict[str, list] = {}
    for r in recordings:
        out.setdefault(str(r.meta.get("setup", "unknown")), []).append(r)
    for name in required:
        if name not in out:
            raise ValueError(
                f"{source} have no recording of setup {name!r}; their setups are "
                f"{', '.join(out) or 'none'}. Set the notebook's train_setup / test_setup "
                f"to one of them."
            )
    return out


def pick_examples(recordings, kinds=("flat", "bumpy", "crack"), *, min_crack_width_m=0.003):
    """The first recording of each surface kind, for a figure.

    The kind is the ground truth's ``truth['kind']``, else ``'crack'`` for a
    crack label and ``'flat'`` otherwise. For ``'crack'`` the first crack
    wider than ``min_crack_width_m`` is taken (a wide crack shows the
    signature best); where none is that wide (a collaborator's narrow cracks,
    or no width known) the widest crack is taken. Kinds with no recording
    are left out.

    Parameters
    ----------
    recordings : sequence of Recording
    kinds : sequence of str
    min_crack_width_m : float

    Returns
    -------
    dict of str to int
        Kind -> index into ``recordings``, in the order of ``kinds``.

    Examples
    --------
    >>> from cracklib.types import CHANNELS, Recording
    >>> t = np.arange(10) / 400
    >>> ch = {c: np.zeros(10) for c in CHANNELS}
    >>> recs = [Recording(t, ch, {"acquisition_id": f"a{k}", "label": lab, "truth": tr})
    ...         for k, (lab, tr) in enumerate([("no_crack", {"kind": "flat"}),
    ...                                        ("crack", {"width_m": 0.0021}),
    ...                                        ("crack", {"width_m": 0.0025})])]
    >>> pick_examples(recs)
    {'flat': 0, 'crack': 2}
    """

    def kind_of(r):
        truth = r.meta.get("truth") or {}
        return truth.get("kind", "crack" if r.label == "crack" else "flat")

    def width(r):
        w = (r.meta.get("truth") or {}).get("width_m")
        return float(w) if isinstance(w, int | float) and not isinstance(w, bool) else np.nan

    out = {}
    for kind in kinds:
        idx = [i for i, r in enumerate(recordings) if kind_of(r) == kind]
        if not idx:
            continue
        if kind == "crack":
            widths = np.array([width(recordings[i]) for i in idx])
            wide = [i for i, w in zip(idx, widths, strict=True) if w > min_crack_width_m]
            if wide:
                idx = wide
            elif np.isfinite(widths).any():
                idx = [idx[int(np.nanargmax(widths))]]
        out[kind] = idx[0]
    return out
