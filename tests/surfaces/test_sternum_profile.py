"""The stand-in sternum's width and thickness profiles: straight between their knots, each knot
rounded by a Gaussian fillet (ribwork.surfaces.placement.filleted_profile), so that its surface
has no folds for the mesh to miss."""
from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ribwork.surfaces.placement import filleted_profile

KNOTS = np.array([0.0, 50.0, 113.0, 155.0, 167.0, 195.0])
WIDTHS = np.array([55.0, 30.0, 34.0, 24.0, 18.0, 6.0])


def test_fillet_is_the_gaussian_smoothed_straight_profile():
    # against a sampled convolution of the piecewise-linear profile (extended straight beyond its
    # ends, as the closed form assumes), away from the ends
    step = 0.01
    d = np.arange(-60.0, 255.0 + step / 2, step)
    straight = np.interp(d, KNOTS, WIDTHS, left=np.nan, right=np.nan)
    first, last = (WIDTHS[1] - WIDTHS[0]) / KNOTS[1], (WIDTHS[-1] - WIDTHS[-2]) / (KNOTS[-1] - KNOTS[-2])
    straight = np.where(d < 0, WIDTHS[0] + first * d, straight)
    straight = np.where(d > KNOTS[-1], WIDTHS[-1] + last * (d - KNOTS[-1]), straight)
    sampled = gaussian_filter1d(straight, sigma=4.0 / step, mode="nearest", truncate=8.0)
    inside = (d >= 0.0) & (d <= KNOTS[-1])
    assert np.abs(filleted_profile(d[inside], KNOTS, WIDTHS, 4.0) - sampled[inside]).max() < 1e-6


def test_fillet_leaves_the_profile_straight_away_from_its_knots():
    # rib 1's costal attachment, 15 mm below the notch, is 35 mm (> 8 fillets) from a knot
    d = np.array([15.0, 25.0, 85.0])
    assert np.allclose(filleted_profile(d, KNOTS, WIDTHS, 4.0), np.interp(d, KNOTS, WIDTHS), atol=1e-9)


def test_filleted_profile_has_no_kink():
    # the straight profile turns by up to 0.56 in slope within a sample at a knot; filleted, the
    # slope changes by at most a fillet's share per step
    d = np.linspace(0.0, 195.0, 19501)
    slope = np.diff(filleted_profile(d, KNOTS, WIDTHS, 4.0)) / np.diff(d)
    straight_slope = np.diff(np.interp(d, KNOTS, WIDTHS)) / np.diff(d)
    assert np.abs(np.diff(straight_slope)).max() > 0.5
    assert np.abs(np.diff(slope)).max() < 0.01 * 0.56 / 4.0 * 1.5
