"""The largest tolerance that still meets the quality target, by bisection with a local check.

A larger ``eps`` passes more segment tests, so it traces fewer rays and leaves more
error: for one method, fill and step the shares of pixels off by more than 1% and 25%
grow with ``eps``, nearly always monotonically. The fewest rays that meet the target
are then at the largest ``eps`` that meets it, ``eps*``. :func:`search_eps` finds it:

1. **Start.** ``eps = lo`` (0), then ``lo + 1 .. lo + check`` until one meets; none:
   the method never meets the target at this step (``None``).
2. **Bisect** between the largest tolerance known to meet and the smallest known to
   fail above it (``hi + 1`` counts as failing, unevaluated) until they are neighbours.
3. **Local check.** Evaluate the ``check`` tolerances just above the failing neighbour;
   if one meets (the error was not monotone there), it becomes the largest known to
   meet and step 2 runs again; else the search ends.

For monotone errors this is exact in about ``log2(hi - lo + 2) + check`` evaluations
(11 for 0..256); for others it returns a tolerance that meets the target and has no
known better one within ``check`` above the first failure. Every evaluated point is
kept and measured, so the report never claims an unmeasured point: its choice is the
point with the fewest rays among those evaluated that meet the target.
"""

from __future__ import annotations

__all__ = ["search_eps", "LOCAL_CHECK"]

#: Tolerances tried above the first failure (and at the start) by the local check.
LOCAL_CHECK: int = 2


def search_eps(meets, lo: int = 0, hi: int = 256, check: int = LOCAL_CHECK):
    """The largest ``eps`` in ``lo..hi`` for which ``meets(eps)`` holds (see the module).

    Parameters
    ----------
    meets : callable
        ``meets(eps) -> bool``; called at most once per tolerance.
    lo, hi : int
        The range searched, ``0 <= lo <= hi``.
    check : int
        Width of the local check, ``>= 0``.

    Returns
    -------
    int or None
        The tolerance found, None when none of ``lo .. lo + check`` meets.
    """
    if not 0 <= lo <= hi or check < 0:
        raise ValueError(f"need 0 <= lo <= hi and check >= 0, got lo={lo}, hi={hi}, check={check}")
    known: dict = {}

    def at(eps: int) -> bool:
        if eps not in known:
            known[eps] = bool(meets(eps))
        return known[eps]

    good = next((e for e in range(lo, min(hi, lo + check) + 1) if at(e)), None)
    if good is None:
        return None
    while True:
        bad = min((e for e, ok in known.items() if not ok and e > good), default=hi + 1)
        while bad - good > 1:
            mid = (good + bad) // 2
            if at(mid):
                good = mid
            else:
                bad = mid
        above = [e for e in range(bad + 1, min(hi, bad + check) + 1) if at(e)]
        if not above:
            return good
        good = max(above)
