"""Percentiles of a campaign's errors with order-statistic confidence intervals.

The ``p``-quantile of ``n`` values is the order statistic ``X_(r)``, ``r = ceil(n p)`` (the
inverse of the empirical distribution function). Its confidence interval is distribution-free:
the number ``B`` of runs below the true quantile is Binomial(n, p), so ``[X_(l), X_(u)]``
covers the quantile with probability ``P(l <= B < u)``; ``l`` and ``u`` are the binomial's
``alpha/2`` and ``1 - alpha/2`` points (``u`` one above), the coverage is computed exactly and
reported. Where the interval needs a rank beyond the runs (too few runs for that tail), that
end is ``None``: the campaign cannot bound it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

#: The percentiles reported.
PERCENTILES = (50.0, 90.0, 99.0, 99.9)


@functools.lru_cache(maxsize=8)
def _log_factorials(n: int) -> np.ndarray:
    """ln k! for k = 0 .. n."""
    return np.concatenate([[0.0], np.cumsum(np.log(np.arange(1, n + 1, dtype=float)))])


@functools.lru_cache(maxsize=64)
def binom_cdf(n: int, p: float) -> np.ndarray:
    """F(k) = P(B <= k) for k = 0 .. n, B ~ Binomial(n, p) (0 < p < 1)."""
    lf = _log_factorials(n)
    k = np.arange(n + 1)
    logpmf = lf[n] - lf - lf[::-1] + k * math.log(p) + (n - k) * math.log1p(-p)
    cdf = np.cumsum(np.exp(logpmf))
    cdf[-1] = 1.0
    return np.minimum(cdf, 1.0)


@dataclass
class Percentile:
    """One percentile of ``n`` values with its confidence interval."""

    p: float  # percent
    value: float
    lower: float | None
    upper: float | None
    coverage: float  # the interval's exact coverage probability
    n: int

    def as_json(self) -> dict:
        return {
            "percentile": self.p,
            "value": self.value,
            "ci_lower": self.lower,
            "ci_upper": self.upper,
            "ci_coverage": self.coverage,
            "n": self.n,
        }


def order_ranks(n: int, p: float, confidence: float = 0.95) -> tuple[int, int, float]:
    """(l, u, coverage): 1-based ranks of the interval ``[X_(l), X_(u)]`` of the
    ``p``-quantile (0 < p < 1) of ``n`` values, and its exact coverage ``F(u-1) - F(l-1)``
    (F the Binomial(n, p) distribution function): ``l`` the largest rank with
    ``F(l-1) <= alpha/2``, ``u`` the smallest with ``F(u-1) >= 1 - alpha/2``. ``l = 0`` or
    ``u = n + 1`` mean no bound on that side."""
    alpha = 1.0 - confidence
    cdf = binom_cdf(n, p)
    below = np.nonzero(cdf <= alpha / 2)[0]  # k = l - 1 candidates
    l = int(below[-1]) + 1 if len(below) else 0
    above = np.nonzero(cdf >= 1 - alpha / 2)[0]
    u = int(above[0]) + 1 if len(above) else n + 1
    f = lambda k: 0.0 if k < 0 else (1.0 if k >= n else float(cdf[k]))  # noqa: E731
    return l, u, f(u - 1) - f(l - 1)


def percentile(values: np.ndarray, p: float, confidence: float = 0.95) -> Percentile:
    """The ``p``-th percentile (percent) of ``values`` with its order-statistic interval."""
    x = np.sort(np.asarray(values, dtype=float))
    n = len(x)
    q = p / 100.0
    r = max(1, math.ceil(n * q - 1e-9))
    l, u, coverage = order_ranks(n, q, confidence)
    return Percentile(
        p=p,
        value=float(x[r - 1]),
        lower=float(x[l - 1]) if 1 <= l <= n else None,
        upper=float(x[u - 1]) if 1 <= u <= n else None,
        coverage=coverage,
        n=n,
    )
