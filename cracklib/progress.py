"""Progress bars: a bar in JupyterLab, a line in a terminal, nothing in an executed report.

The library's long loops take ``progress=True`` and call :func:`progress_bar`, a
:class:`tqdm.tqdm` with two differences: with ipywidgets installed it is
``tqdm.auto``'s widget (a bar in JupyterLab, where a text bar is a red stderr box),
and it is off wherever ``$CRACKLIB_PROGRESS`` is ``0``. The suite runner sets that
variable for the notebooks it executes, so the executed notebooks and the report carry
no progress lines; the runner's own bars (over the notebooks and their cells) stay.
"""

from __future__ import annotations

import os

__all__ = ["ENV", "enabled", "progress_bar"]

#: Environment variable that turns the library's progress bars off when ``0``.
ENV = "CRACKLIB_PROGRESS"


def enabled() -> bool:
    """Whether progress bars may show (``$CRACKLIB_PROGRESS`` is not ``0``).

    >>> import os
    >>> os.environ["CRACKLIB_PROGRESS"] = "0"
    >>> enabled()
    False
    >>> del os.environ["CRACKLIB_PROGRESS"]
    >>> enabled()
    True
    """
    return os.environ.get(ENV, "1").strip() != "0"


def progress_bar(iterable=None, *, disable: bool = False, **kwargs):
    """A tqdm bar over ``iterable``, off when ``disable`` or when :func:`enabled` is False.

    >>> sum(progress_bar(range(4), desc="demo", disable=True))
    6
    """
    disable = disable or not enabled()
    try:
        import ipywidgets  # noqa: F401 - tqdm.auto's widget needs it
        from tqdm.auto import tqdm
    except ImportError:
        from tqdm import tqdm
    return tqdm(iterable, disable=disable, **kwargs)
