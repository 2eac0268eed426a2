"""torch settings shared by the networks (detector, segmenter, CNNs).

Denormal flushing, a thread count for a block, the C allocator's reuse of freed memory,
and the default device.
"""

from __future__ import annotations

import contextlib
import functools

__all__ = ["flush_denormals", "torch_threads", "keep_freed_memory"]


@contextlib.contextmanager
def flush_denormals():
    """Within the block, subnormal floats are flushed to zero on CPU.

    Once a network's loss saturates (the emulator's P channel separates the
    classes almost perfectly), its gradients fall below 1.2e-38 and every
    convolution spends most of its time in the CPU's slow subnormal path:
    a CNN epoch on 180 samples took 4.5 s instead of 1.5 s (2 threads).
    cracklib trains and runs its networks inside this block.

    The flag (``torch.set_flush_denormal``) is per thread. torch's worker
    threads inherit it from the thread that starts them, at the first
    parallel operation of the process: started inside the block they keep
    it (they only ever run torch's kernels); started earlier, without it,
    only the calling thread flushes and the gain is partial. On leaving the
    block the calling thread gets IEEE behaviour (the default) back, so
    numpy code after it sees subnormals again. Subnormals are far below
    anything the models resolve; the training curves are unchanged to the
    printed digits.

    Examples
    --------
    >>> import numpy as np
    >>> with flush_denormals():
    ...     pass
    >>> bool(np.float64(1e-310) > 0)  # subnormals are back outside the block
    True
    """
    import torch

    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


@contextlib.contextmanager
def torch_threads(n: int | None):
    """Within the block torch runs on ``n`` threads (None: as it was); restored after.

    Examples
    --------
    >>> import torch
    >>> before = torch.get_num_threads()
    >>> with torch_threads(1):
    ...     torch.get_num_threads()
    1
    >>> torch.get_num_threads() == before
    True
    """
    import torch

    before = torch.get_num_threads()
    if n is not None and n != before:
        torch.set_num_threads(int(n))
    try:
        yield
    finally:
        if torch.get_num_threads() != before:
            torch.set_num_threads(before)


#: glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: Blocks up to this size come from the heap and are reused once freed (glibc's upper bound
#: for the mmap threshold on 64-bit: 32 MiB); freed heap above 1 GiB goes back to the system.
_MMAP_THRESHOLD = 32 * 1024**2
_TRIM_THRESHOLD = 1024**3


@functools.cache
def keep_freed_memory() -> bool:
    """Let this process reuse freed blocks of up to 32 MiB instead of mapping fresh pages.

    glibc serves blocks above its mmap threshold (128 KiB at start, raised as such blocks
    are freed) with fresh memory maps, and returns freed heap above its trim threshold
    to the system: a CNN training step allocates and frees the same maps of several
    megabytes (16 x 16 x 150 x 150 floats: 23 MB in the first block), so every step paid
    the page faults of touching new pages (measured: ~15 % of a 2-core step). Called
    once per process (by :func:`cracklib.tactile.fit_cnn`); the process keeps up to
    1 GiB of freed heap. The numbers computed are unchanged. Elsewhere than glibc
    (macOS, musl, Windows) nothing is done.

    Returns
    -------
    bool
        Whether the allocator's settings were changed.
    """
    import ctypes
    import ctypes.util
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    ok = mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD) == 1
    return bool(mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD) == 1 and ok)


def _default_device():
    import torch

    return torch.device("cuda" if torch.cuda.is_available() else "cpu")
