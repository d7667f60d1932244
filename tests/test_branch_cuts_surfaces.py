"""Branch cuts and eigenvalue surfaces near EP pairs, against the line Im c = 0 and eqs. (s14), (p12)."""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6, string


def string_ep_pair(n, m, d, mu=0.0):
    fam = string.family()
    _, w0 = string.crossing(n, 1, m, -1)
    eps = [
        pf.locate_ep(fam, {"Omega": O, "k": k, "lambda": 1j * w0}, ("Omega", "k"), {"d": d, "mu": mu})
        for O, k in string.exceptional_points(n, m, 1, d, mu)
    ]
    assert all(ep.success for ep in eps)
    return fam, eps


def test_string_cuts_a_segment_of_coinciding_frequencies_between_the_eps_and_two_rays():
    n, m, d = 1, 2, 0.05
    fam, eps = string_ep_pair(n, m, d)
    Omega0, _ = string.crossing(n, 1, m, -1)
    window = {"Omega": (Omega0 - 0.05, Omega0 + 0.05), "k": (-0.06, 0.06)}
    cuts = pf.branch_cuts(fam, eps[0], window=window, others=eps)
    segment = next(c for c in cuts if c.kind == "segment")
    ray = next(c for c in cuts if c.kind == "ray")
    assert segment.coincide == "Im" and segment.end is eps[1]  # the coffee filter's cut joins the pair
    assert segment.params["Omega"][-1] == eps[1].params["Omega"] and segment.eigenvalues[-1, 0] == eps[1].eigenvalue
    assert ray.coincide == "Re" and ray.status == "completed"  # the viaduct's cut runs outward
    for cut, part in ((segment, np.imag), (ray, np.real)):
        lam = cut.eigenvalues
        assert np.max(np.abs(part(lam[:, 0] - lam[:, 1]))) <= 1e-10
        inner = lam[1:-1] if cut.kind == "segment" else lam[1:]
        assert np.min(np.abs(inner[:, 0] - inner[:, 1])) > 0  # off the EPs the pair is split
        for x, y, pair in zip(cut.params["Omega"], cut.params["k"], lam):
            for z in pair:
                assert abs(np.linalg.det(fam.matrix(z, {"Omega": x, "k": y, "d": d}))) <= 1e-10


def test_string_segment_converges_to_the_line_im_c_zero():
    n, m = 1, 2
    Omega0, _ = string.crossing(n, 1, m, -1)
    ds = np.array([0.04, 0.02, 0.01])
    errors = []
    for d in ds:
        fam, eps = string_ep_pair(n, m, d)
        window = {"Omega": (Omega0 - 0.05, Omega0 + 0.05), "k": (-0.06, 0.06)}
        segment = next(c for c in pf.branch_cuts(fam, eps[0], window=window, others=eps) if c.kind == "segment")
        errors.append(np.max(np.abs(segment.params["k"] - string.branch_cut(n, m, 1, segment.params["Omega"], d))))
    assert np.polyfit(np.log(ds), np.log(errors), 1)[0] == pytest.approx(2.0, abs=0.25)


def test_printed_s17_misses_the_eps_of_s16():
    # eq. (s17) as printed is not the line Im c = 0 of (s15) for m != n; the corrected line passes through (s16)
    for n, m, d, mu in [(1, 2, 0.3, 0.0), (2, 3, 0.1, 0.05)]:
        for O, k in string.exceptional_points(n, m, 1, d, mu):
            assert string.branch_cut(n, m, 1, O, d, mu) == pytest.approx(k, rel=1e-12)
            assert abs(string.branch_cut_as_printed(n, m, 1, O, d, mu) - k) > 0.1 * abs(k)
            assert string.c_coefficient(n, m, 1, O, k, d, mu) == pytest.approx(0, abs=1e-14)


def test_rotor_segment_lies_near_the_line_im_c_zero():
    b1 = next(b for b in rotor6.unperturbed_branches() if (b.s, b.alpha, b.epsilon) == (1, 1, 1))
    b2 = next(b for b in rotor6.unperturbed_branches() if (b.s, b.alpha, b.epsilon) == (2, 1, -1))
    fam = rotor6.family()
    fixed = {"delta": 0.002, "nu": 0.004}
    Omega0, omega0 = rotor6.crossing(b1, b2)
    eps = [
        pf.locate_ep(fam, {"Omega": O, "kappa": k, "lambda": 1j * omega0}, ("Omega", "kappa"), fixed)
        for O, k in rotor6.exceptional_points(b1, b2, **fixed)
    ]
    window = {"Omega": (Omega0 - 0.02, Omega0 + 0.02), "kappa": (-0.01, 0.01)}
    cuts = pf.branch_cuts(fam, eps[0], window=window, others=eps)
    segment = next(c for c in cuts if c.kind == "segment")
    assert segment.coincide == "Im" and segment.end is eps[1]
    line = np.array([rotor6.branch_cut(b1, b2, O, **fixed) for O in segment.params["Omega"]])
    assert np.max(np.abs(segment.params["kappa"] - line)) <= 0.05 * np.ptp(segment.params["kappa"])


def test_surfaces_are_continued_sheets_of_eigenvalues_close_to_s14():
    n, m, d = 1, 2, 0.02
    fam = string.family()
    Omega0, w0 = string.crossing(n, 1, m, -1)
    x = np.linspace(Omega0 - 0.01, Omega0 + 0.01, 7)
    y = np.linspace(-0.02, 0.02, 7)
    S = pf.eigenvalue_surfaces(fam, ("Omega", "k"), x, y, 1j * w0, {"d": d})
    assert S.status == "completed" and S.eigenvalues.shape == (7, 7, 2)
    for j in range(7):
        for i in range(7):
            pair = S.eigenvalues[j, i]
            values = {"Omega": x[i], "k": y[j], "d": d}
            assert all(abs(np.linalg.det(fam.matrix(z, values))) <= 1e-10 for z in pair)
            first = string.sensitivity(n, m, 1, x[i], y[j], d)
            error = min(max(abs(pair - first)), max(abs(pair - first[::-1])))
            assert error <= 5 * (0.03) ** 2  # first order in the distance from the DP
    # sheet labels along each row agree with the first-order pair (s14) tracked on a fine grid from x[0]
    fine = np.linspace(x[0], x[-1], 2001)
    for j in range(7):
        tracked = S.eigenvalues[j, 0].copy()
        reference = [tracked]
        for xf in fine[1:]:
            pair = string.sensitivity(n, m, 1, xf, y[j], d)
            if abs(pair[0] - tracked[0]) + abs(pair[1] - tracked[1]) > abs(pair[1] - tracked[0]) + abs(
                pair[0] - tracked[1]
            ):
                pair = pair[::-1]
            tracked = pair
            reference.append(pair)
        reference = np.array(reference)[np.searchsorted(fine, x[1:] - 1e-12)]
        assert np.all(np.abs(S.eigenvalues[j, 1:] - reference) <= 5 * 0.03**2), f"a sheet changed labels in row {j}"


def test_bad_input():
    fam, eps = string_ep_pair(1, 2, 0.1)
    with pytest.raises(pf.InvalidInputError, match="window"):
        pf.branch_cuts(fam, eps[0], window={"Omega": (0, 1)})
    with pytest.raises(pf.InvalidInputError, match="monotonic"):
        pf.eigenvalue_surfaces(fam, ("Omega", "k"), [0.3], [0.0, 0.1], 1.3j, {"d": 0.1})
