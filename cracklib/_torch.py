"""torch settings shared by the networks (detector, segmenter, CNNs).

Denormal flushing and the default device.
"""

from __future__ import annotations

import contextlib

__all__ = ["flush_denormals"]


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


def _default_device():
    import torch

    return torch.device("cuda" if torch.cuda.is_available() else "cpu")
