"""Keep freed memory in the process: no page-fault churn in array-heavy loops.

glibc's malloc hands blocks above a threshold (128 kB at start, raised dynamically) to
``mmap`` and gives the top of the heap back to the kernel once more than twice that is
free. A study chunk allocates and frees arrays of 0.1-40 MB hundreds of times, so each
one came back as fresh pages, faulted in and zeroed one by one: measured, the metrics of
a chunk ran 3x slower (12 ns per element and pass instead of 1) and a 1e6-run study took
2.2 million minor page faults. Raising both thresholds keeps those blocks in the heap and
reuses them; the peak memory is unchanged (it is the peak), only not returned early.
"""

from __future__ import annotations

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
TRIM_THRESHOLD_B = 1 << 30
"""Free memory at the top of the heap kept before any is returned [B]."""
MMAP_THRESHOLD_B = 32 << 20
"""Blocks at least this large still get their own mapping [B] (glibc's maximum)."""

_done = False


def keep_freed_memory() -> bool:
    """Set the two malloc thresholds once per process; True if glibc took them.

    Elsewhere (another C library, no ctypes) nothing happens and False is returned.
    """
    global _done
    if _done:
        return True
    try:
        import ctypes
        libc = ctypes.CDLL(None)
        ok = (libc.mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_B) == 1
              and libc.mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD_B) == 1)
    except (OSError, AttributeError, ValueError):
        return False
    _done = ok
    return ok
