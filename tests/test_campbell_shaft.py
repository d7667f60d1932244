"""The shaft (e1): divergence between the critical speeds, flutter onset with damping and circulatory force."""

import numpy as np
import pytest

import pathfollow as pf
from problems import shaft


@pytest.mark.parametrize("kappa", [0.4, 0.1])
def test_divergence_between_the_critical_speeds(kappa):
    # with k2 = k1 + kappa the undamped shaft diverges exactly for sqrt(k1) < |Omega| < sqrt(k2)
    cd = pf.campbell(shaft.family(), "Omega", (0.0, 3.0), fixed={"kappa": kappa})
    events = cd.stability_events
    assert {e.kind for e in events} == {"divergence"}
    ends = sorted({round(e.p, 12) for e in events})
    assert np.allclose(ends, [2.0, np.sqrt(4 + kappa)], atol=1e-10)
    assert all(abs(e.eigenvalue) < 1e-6 for e in events)


def test_divergence_at_negative_critical_speed():
    cd = pf.campbell(shaft.family(), "Omega", (-3.0, 0.0), fixed={"kappa": 0.4})
    ends = sorted({round(e.p, 12) for e in cd.stability_events})
    assert np.allclose(ends, [-np.sqrt(4.4), -2.0], atol=1e-10)


@pytest.mark.parametrize("mu, beta", [(0.1, 0.02), (0.2, 0.1)])
def test_flutter_onset_with_damping_and_circulatory_force(mu, beta):
    # isotropic shaft, z = u + i v: z'' + (mu + 2i Omega) z' + (k - Omega^2 - i beta) z = 0; lam = i w on the
    # boundary gives w = beta / mu and (w + Omega)^2 = k, so flutter sets in at Omega = sqrt(k) - beta / mu
    cd = pf.campbell(shaft.family(), "Omega", (0.0, 3.0), fixed={"mu1": mu, "mu2": mu, "beta": beta})
    (onset,) = {round(e.p, 10) for e in cd.stability_events}
    assert abs(onset - (2 - beta / mu)) <= 1e-9
    (flutter,) = [e for e in cd.stability_events if e.kind == "flutter"]  # once for the conjugate pair
    assert flutter.direction == 1 and flutter.conjugate is not None
    assert abs(flutter.eigenvalue.imag - beta / mu) <= 1e-8
