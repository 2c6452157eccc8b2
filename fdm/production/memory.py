"""Memory of a run: the ``rss_mb`` column of series.csv (peak resident set size of each step,
`fdm.production.run.rss_mb`) summarised as the growth after step 50, and its gate: the peak of
the last steps within `MAX_GROWTH` (10%) of the peak around step 50, i.e. memory bounded over a
run."""
from __future__ import annotations

import numpy as np

#: steps whose peak is the reference (around step 50) and the share of the run that is "the end"
REFERENCE_STEPS = (40, 60)
LAST_SHARE = 0.1
#: the gate: growth of the end's peak over the reference peak
MAX_GROWTH = 0.10


def summary(cols):
    """{'reference_mb', 'last_mb', 'growth', 'max_mb', 'steps'} of a series (dict of arrays with
    'step' and 'rss_mb'), or None when the series has no rss_mb numbers past step 60."""
    if "rss_mb" not in cols:
        return None
    step, rss = np.asarray(cols["step"]), np.asarray(cols["rss_mb"], float)
    ok = np.isfinite(rss)
    ref = ok & (step >= REFERENCE_STEPS[0]) & (step <= REFERENCE_STEPS[1])
    if not ref.any() or step[ok].max() <= REFERENCE_STEPS[1]:
        return None
    n_last = max(1, int(round(LAST_SHARE * ok.sum())))
    last = rss[ok][-n_last:]
    r = float(rss[ref].max())
    return {"reference_mb": r, "last_mb": float(last.max()), "growth": float(last.max() / r - 1.0),
            "max_mb": float(rss[ok].max()), "steps": int(step[ok].max()) + 1}


def line(cols):
    """One Markdown sentence on a run's memory (empty when the series cannot say)."""
    s = summary(cols)
    if s is None:
        return ""
    verdict = "within" if s["growth"] <= MAX_GROWTH else "ABOVE"
    return (f"Memory (rss_mb, peak RSS per step): {s['reference_mb']:.0f} MB around step 50, {s['last_mb']:.0f} MB "
            f"in the last {LAST_SHARE:.0%} of the {s['steps']} steps ({s['growth']:+.1%}, {verdict} the "
            f"{MAX_GROWTH:.0%} gate); largest {s['max_mb']:.0f} MB.")
