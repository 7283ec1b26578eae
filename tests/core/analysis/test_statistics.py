"""McNemar's paired tests (exact and mid-p) against hand-computed binomial values."""

from __future__ import annotations

import math

import pytest

from ebn_core.analysis.statistics import mcnemar_exact, mcnemar_mid_p, paired_discordance


def test_exact_p_is_twice_the_binomial_tail() -> None:
    # 1 vs 5 discordant pairs: 2 * (C(6,0) + C(6,1)) / 2^6 = 14 / 64
    assert mcnemar_exact(1, 5) == pytest.approx(14 / 64)
    assert mcnemar_exact(5, 1) == pytest.approx(14 / 64)


def test_mid_p_subtracts_the_observed_split() -> None:
    # 14/64 - C(6,1)/64 = 8/64
    assert mcnemar_mid_p(1, 5) == pytest.approx(8 / 64)


def test_no_discordant_pair_gives_no_evidence() -> None:
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_mid_p(0, 0) == 1.0


def test_balanced_split_is_capped_at_one() -> None:
    assert mcnemar_exact(4, 4) == 1.0
    assert mcnemar_mid_p(4, 4) <= 1.0


def test_lopsided_split_is_significant() -> None:
    assert mcnemar_exact(0, 10) == pytest.approx(2 / 1024)
    assert mcnemar_mid_p(0, 10) == pytest.approx(1 / 1024)
    assert mcnemar_mid_p(2, 20) < 0.001


def test_large_counts_stay_finite() -> None:
    value = mcnemar_exact(480, 520)
    assert 0.0 < value < 1.0 and math.isfinite(value)


def test_paired_discordance_counts_each_side() -> None:
    assert paired_discordance([True, True, False, False], [True, False, True, True]) == (1, 2)
    with pytest.raises(ValueError, match="equal lengths"):
        paired_discordance([True], [True, False])


def test_negative_counts_are_rejected() -> None:
    with pytest.raises(ValueError, match=">= 0"):
        mcnemar_exact(-1, 2)
