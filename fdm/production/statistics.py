"""Time averages of correlated series with honest standard errors (Section 7).

- `block_se`: Flyvbjerg-Petersen blocking. The series is halved into block means repeatedly;
  the naive SE of the block means grows with the block size until the blocks are longer than
  the correlation time and then plateaus. We report the largest estimate over the levels that
  keep at least `min_blocks` blocks (a conservative plateau read-off) and the block size it
  used; the effective number of independent samples is (sigma / SE)^2.
- `mser_truncation`: the start-up transient to discard, detected by MSER-5 (White 1997):
  batch the series in means of 5 and pick the truncation d that minimises the variance of the
  remaining mean, var(x[d:]) / (n - d), searched over the first half of the series.
- `summarize`: both, per column.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def block_se(x, min_blocks=16):
    """Standard error of the mean of a correlated series by blocking.

    Parameters
    ----------
    x : (n,) series
    min_blocks : smallest number of blocks a level may have to be considered

    Returns
    -------
    se : float, block : int (block length of the chosen level), levels : list of (block, se)
    """
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    n = x.size
    if n < 2:
        return float("nan"), 1, []
    levels = []
    b, y = 1, x.copy()
    while y.size >= min_blocks:
        levels.append((b, float(np.std(y, ddof=1) / np.sqrt(y.size))))
        m = y.size // 2
        y = 0.5 * (y[0:2 * m:2] + y[1:2 * m:2])
        b *= 2
    if not levels:
        return float(np.std(x, ddof=1) / np.sqrt(n)), 1, []
    k = int(np.argmax([s for _, s in levels]))
    return levels[k][1], levels[k][0], levels


def mser_truncation(x, batch=5):
    """Start-up transient length (number of samples to discard) by MSER-`batch`.

    Returns
    -------
    int, a multiple of `batch`, at most half the series
    """
    x = np.asarray(x, float)
    nb = x.size // batch
    if nb < 4:
        return 0
    y = x[: nb * batch].reshape(nb, batch).mean(axis=1)
    best, arg = np.inf, 0
    for d in range(nb // 2 + 1):
        z = y[d:]
        v = np.var(z) / z.size
        if v < best:
            best, arg = v, d
    return arg * batch


@dataclass
class Stat:
    """Mean of one series after the detected transient, with its blocking SE."""

    mean: float
    se: float
    std: float
    n: int
    discarded: int
    block: int

    @property
    def n_eff(self):
        return (self.std / self.se) ** 2 if self.se > 0 else float(self.n)


def stat(x, discard=None, min_blocks=16):
    """`Stat` of a series; `discard` None = detect it with `mser_truncation`."""
    x = np.asarray(x, float)
    d = mser_truncation(x) if discard is None else int(discard)
    y = x[d:]
    y = y[np.isfinite(y)]
    if y.size == 0:
        return Stat(float("nan"), float("nan"), float("nan"), 0, d, 1)
    se, b, _ = block_se(y, min_blocks=min_blocks)
    return Stat(float(y.mean()), se, float(np.std(y, ddof=1)) if y.size > 1 else 0.0, int(y.size), d, b)


def summarize(columns, keys, transient_key="eta_r", min_blocks=16):
    """Statistics of several series with one common discarded transient.

    The transient is detected on `transient_key` and on each key, and the largest is discarded
    from all series (one common averaging window).

    Parameters
    ----------
    columns : dict name -> (n,) array
    keys : names to summarise

    Returns
    -------
    dict name -> Stat, int discarded
    """
    d = max([mser_truncation(columns[k]) for k in keys] + [mser_truncation(columns[transient_key])])
    return {k: stat(columns[k], discard=d, min_blocks=min_blocks) for k in keys}, d


def spread(x):
    """The spread of a set of independent errors (configurations, snapshots): the sample standard
    deviation (ddof 1), 0.0 for a single value. The one definition every systematic-error
    spread of the reports uses, so that spreads from different sources (phi bands of
    configurations, per-run snapshots) can share one column of a report."""
    x = np.asarray(x, float)
    return float(np.std(x, ddof=1)) if x.size > 1 else 0.0
