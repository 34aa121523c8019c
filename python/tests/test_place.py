"""place() follows python-control's convention (eig(A - B K) = poles) and is as accurate as
control.place / scipy.signal.place_poles on the poles it places (accuracy compared, not gains)."""

from __future__ import annotations

import numpy as np
import pytest

import obsblock

from conftest import stray_lists


def placed_error(a, b, k, poles):
    """Largest relative distance of a requested pole to the spectrum of A - B K (matched)."""
    achieved = list(np.linalg.eigvals(a - b @ k))
    worst = 0.0
    for p in sorted(poles, key=lambda z: (z.real, z.imag)):
        j = int(np.argmin([abs(z - p) for z in achieved]))
        worst = max(worst, abs(achieved.pop(j) - p) / abs(p))
    return worst


def random_system(seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((8, 8))
    b = rng.standard_normal((8, 2))
    if seed % 2 == 0:
        poles = -np.arange(1.0, 9.0) * 0.5
    else:
        pairs = [complex(-1.0 - k, 0.5 + k) for k in range(3)]
        poles = np.array(pairs + [z.conjugate() for z in pairs] + [-0.7, -3.3])
    return a, b, poles


@pytest.mark.parametrize("backend", ["faer", "nalgebra"])
def test_as_accurate_as_python_control(backend):
    control = pytest.importorskip("control")
    ours, theirs = [], []
    for seed in range(20):
        a, b, poles = random_system(seed)
        k = obsblock.place(a, b, poles, backend=backend)
        assert k.shape == (2, 8) and k.dtype == np.float64
        ours.append(placed_error(a, b, k, poles))
        theirs.append(placed_error(a, b, np.asarray(control.place(a, b, poles)), poles))
    ours, theirs = np.array(ours), np.array(theirs)
    # every system to near rounding level, and no worse than python-control's beyond a small factor
    assert ours.max() < 1e-9, ours
    assert np.all(ours <= 10 * theirs + 1e-12), (ours, theirs)
    assert np.median(ours) <= 2 * np.median(theirs) + 1e-14, (np.median(ours), np.median(theirs))


def test_agrees_with_scipy_place_poles_on_the_poles():
    signal = pytest.importorskip("scipy.signal")
    a, b, poles = random_system(3)
    ours = obsblock.place(a, b, poles)
    theirs = signal.place_poles(a, b, poles).gain_matrix
    assert placed_error(a, b, ours, poles) < 1e-9
    assert placed_error(a, b, theirs, poles) < 1e-6


def test_placement_reports_the_diagnostics():
    a, b, poles = random_system(1)
    report = obsblock.placement(a, b, poles)
    assert report["accurate"] and report["partial"] is None
    assert report["gain"].shape == (2, 8)
    assert report["computed_poles"].dtype == np.complex128
    assert np.array_equal(report["gain"], obsblock.place(a, b, poles))
    assert report["relative_errors"].max() == report["max_rel_error"]
    assert stray_lists(report) == []


def test_partial_placement_keeps_the_other_modes():
    rng = np.random.default_rng(7)
    a = rng.standard_normal((6, 6))
    b = rng.standard_normal((6, 1))
    modes = np.linalg.eigvals(a)
    slowest = sorted(modes, key=lambda z: -z.real)
    count = 2 if abs(slowest[0].imag) > 0 or abs(slowest[1].imag) == 0 else 3
    poles = np.array([-5.0 - k for k in range(count)])
    k = obsblock.place(a, b, poles, partial=True)
    closed = np.linalg.eigvals(a - b @ k)
    for z in slowest[count:]:
        assert np.min(np.abs(closed - z)) < 1e-8 * max(1, abs(z))
    assert placed_error(a, b, k, poles) < 1e-9
    report = obsblock.placement(a, b, poles, partial=True)
    assert report["partial"]["moved_modes"].dtype == np.complex128
    assert stray_lists(report) == []
