"""Statistics for the reports: confidence intervals of success rates and paired tests (McNemar)."""

from __future__ import annotations

import math
from collections.abc import Sequence


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % with the default z).

    Args:
        successes: The number of successes, 0 <= successes <= n.
        n: The number of trials; with n = 0 the interval is the whole of [0, 1].
        z: The standard normal quantile of the interval's confidence.

    Returns:
        (low, high), both within [0, 1].
    """
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"wilson_interval needs 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    # at p = 0 and p = 1 an end is exactly 0 or 1; rounding must not move it
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value of paired outcomes.

    ``only_a`` and ``only_b`` are the discordant pairs (episodes that only behaviour a, or only
    b, solved); under the null hypothesis each discordant pair goes either way with probability
    1/2, so p = 2 P(X <= min(only_a, only_b)) for X ~ Binomial(only_a + only_b, 1/2), capped at 1.
    """
    _check_counts(only_a, only_b)
    discordant = only_a + only_b
    if discordant == 0:
        return 1.0
    smaller = min(only_a, only_b)
    return min(1.0, 2.0 * _binomial_half_cdf(smaller, discordant))


def mcnemar_mid_p(only_a: int, only_b: int) -> float:
    """The mid-p McNemar test: the exact p-value minus the probability of the observed split.

    Less conservative than the exact test, with close to nominal size (Fagerland, Lydersen and
    Laake 2013 recommend it for paired binary outcomes).
    """
    _check_counts(only_a, only_b)
    discordant = only_a + only_b
    if discordant == 0:
        return 1.0
    smaller = min(only_a, only_b)
    return min(1.0, 2.0 * _binomial_half_cdf(smaller, discordant) - _binomial_half_pmf(smaller, discordant))


def paired_discordance(a: Sequence[bool], b: Sequence[bool]) -> tuple[int, int]:
    """(only a succeeded, only b succeeded) over paired outcomes of equal length."""
    if len(a) != len(b):
        raise ValueError(f"paired outcomes need equal lengths, not {len(a)} and {len(b)}")
    only_a = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    only_b = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    return only_a, only_b


def _check_counts(only_a: int, only_b: int) -> None:
    if only_a < 0 or only_b < 0:
        raise ValueError(f"discordant counts must be >= 0, not {only_a} and {only_b}")


def _binomial_half_pmf(k: int, n: int) -> float:
    return math.exp(math.lgamma(n + 1) - math.lgamma(k + 1) - math.lgamma(n - k + 1) - n * math.log(2.0))


def _binomial_half_cdf(k: int, n: int) -> float:
    return math.fsum(_binomial_half_pmf(i, n) for i in range(k + 1))
