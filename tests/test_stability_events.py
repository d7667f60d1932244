"""Stability events against closed-form thresholds: reported once, located to 1e-10, on every method.

The damped Jeffcott rotor ``m z'' + (c_e + c_i) z' + (k - i c_i Omega) z = 0`` (``z = x + i y``,
internal damping ``c_i`` rotating with the shaft, external ``c_e``) loses stability where
``lam = i w`` solves it: ``w = sqrt(k / m)`` and ``Omega_th = sqrt(k / m) (1 + c_e / c_i)``. As a
real 2-dof model ``M = m I``, ``C = (c_e + c_i) I``, ``K = k I + c_i Omega [[0, 1], [-1, 0]]``, its
eigenvalues come in conjugate pairs and the forward whirl pair crosses there: one flutter event.
The same model is built in SI units and nondimensionally (``m = k = 1``).
"""

import numpy as np
import pytest

import pathfollow as pf
from problems import shaft

METHODS = ["auto", "arclength", "track", "eig"]


def jeffcott(m, k, c_e, c_i):
    J = np.array([[0.0, 1.0], [-1.0, 0.0]])
    fam = pf.QuadraticFamily(m * np.eye(2), (c_e + c_i) * np.eye(2), lambda Omega: k * np.eye(2) + c_i * Omega * J)
    return fam, np.sqrt(k / m) * (1 + c_e / c_i)


SI = jeffcott(10.0, 1e6, 20.0, 40.0)  # 316 rad/s natural frequency, threshold 474 rad/s
UNIT = jeffcott(1.0, 1.0, 0.02 / np.sqrt(10.0), 0.04 / np.sqrt(10.0))  # the same damping ratios


def grids(threshold):
    on = np.linspace(0.0, 2 * threshold, 201)
    on[100] = threshold  # Re lam = 0 to rounding at an output value
    off = np.linspace(0.0, 2 * threshold, 137)  # the threshold between two output values
    return {"on": on, "off": off}


@pytest.mark.parametrize("units", ["SI", "unit"])
@pytest.mark.parametrize("grid", ["on", "off"])
@pytest.mark.parametrize("method", METHODS)
def test_internal_damping_threshold_once_on_every_method(units, grid, method):
    fam, threshold = SI if units == "SI" else UNIT
    p_eval = grids(threshold)[grid]
    cd = pf.campbell(fam, "Omega", (0.0, 2 * threshold), p_eval=p_eval, method=method)
    assert all(br.status == "completed" for br in cd.branches)
    (event,) = cd.stability_events
    assert event.kind == "flutter" and event.direction == 1 and event.conjugate is not None
    assert abs(event.p - threshold) <= 1e-10 * threshold
    assert abs(event.eigenvalue - 1j * threshold / 1.5) <= 1e-8 * threshold


@pytest.mark.parametrize("span", ["ends", "starts"])
@pytest.mark.parametrize("method", METHODS)
def test_threshold_at_a_span_end(span, method):
    fam, threshold = UNIT
    a, b = (0.5 * threshold, threshold) if span == "ends" else (threshold, 1.5 * threshold)
    cd = pf.campbell(fam, "Omega", (a, b), p_eval=np.linspace(a, b, 21), method=method)
    (event,) = cd.stability_events
    assert abs(event.p - threshold) <= 1e-10 * threshold and event.direction == 1


def test_threshold_without_output_values():
    fam, threshold = SI
    cd = pf.campbell(fam, "Omega", (0.0, 2 * threshold))
    (event,) = cd.stability_events
    assert abs(event.p - threshold) <= 1e-10 * threshold


@pytest.mark.parametrize("method", ["arclength", "track", "eig"])
def test_undamped_shaft_diverges_once_between_its_critical_speeds(method):
    # k2 = k1 + kappa: divergence exactly for sqrt(k1) < Omega < sqrt(k2), Re lam = 0 to rounding elsewhere
    kappa = 0.5
    cd = pf.campbell(
        shaft.family(), "Omega", (0.0, 4.0), fixed={"kappa": kappa}, p_eval=np.linspace(0, 4, 401), method=method
    )
    events = cd.stability_events
    assert [(e.kind, e.direction) for e in events] == [("divergence", 1), ("divergence", -1)]
    assert abs(events[0].p - 2.0) <= 1e-10 and abs(events[1].p - np.sqrt(4 + kappa)) <= 1e-10
