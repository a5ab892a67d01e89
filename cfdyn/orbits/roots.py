"""The root of a test function between two branch points: regula falsi with the Illinois
modification, the one root finder of ``branch_events.locate`` and ``contracting._locate``.

Regula falsi keeps a bracket ``[a, b]`` with ``f(a) f(b) < 0`` and tries the secant root;
the Illinois modification halves the value kept at an end retained twice in a row (Dowell &
Jarratt, BIT 11, 1971), which restores superlinear convergence on a strongly curved function
where the plain method leaves one end fixed.  Bisection where the secant leaves the bracket.
After the loop one secant step across the final bracket with its ends' true (unhalved)
values.  The trial with the smallest ``|f|`` is the located point.

A trial can fail (the corrector does not converge): at a grazing orbit itself Newton can
cycle between the two sides of the kink (docs/orbits.md).  A failed trial is moved once
halfway to the far end of the bracket, off that orbit; a second failure ends the search.
"""

from __future__ import annotations

ITERATIONS = 60


def illinois(trial, a, fa, b, fb, converged, best=None):
    """The located point between ``a`` and ``b`` (``fa * fb < 0``): ``trial(x)`` returns
    ``(f(x), point)`` or ``(None, None)`` where it fails; ``converged(a, b, fc)`` says when the
    bracket is small enough; ``best`` an ``(f, point)`` already known (an end that was itself
    a trial).  Returns the point of the trial with the smallest ``|f|``, or None where two
    trials in a row failed."""
    kept = None  # the end retained by the last trial
    value_at = {a: fa, b: fb}  # the test function at each trial (the ends' unhalved values)
    best_f, at = (float("inf"), None) if best is None else (abs(best[0]), best[1])
    for _ in range(ITERATIONS):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not min(a, b) < c < max(a, b):
            c = 0.5 * (a + b)
        fc, pc = trial(c)
        if fc is None:  # Newton can cycle at the grazing orbit itself: a trial off it instead
            c = 0.5 * (c + (a if abs(c - a) > abs(c - b) else b))
            fc, pc = trial(c)
        if fc is None:
            return None
        value_at[c] = fc
        if abs(fc) <= best_f:
            at, best_f = pc, abs(fc)
        if fc * fa < 0:
            b, fb = c, fc
            if kept == "a":
                fa *= 0.5
            kept = "a"
        else:
            a, fa = c, fc
            if kept == "b":
                fb *= 0.5
            kept = "b"
        if converged(a, b, fc):
            break
    if best_f != 0.0:  # one secant step across the final bracket, with the true end values
        fa0, fb0 = value_at[a], value_at[b]
        c = b - fb0 * (b - a) / (fb0 - fa0) if fb0 != fa0 else 0.5 * (a + b)
        if min(a, b) < c < max(a, b):
            fc, pc = trial(c)
            if fc is not None and abs(fc) < best_f:
                at = pc
    return at


__all__ = ["illinois"]
