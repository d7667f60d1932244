"""Campbell diagrams of the rotor (i1) against the paper's closed forms (i5), (p5) and (c5)."""

import itertools

import numpy as np
import pytest
from references import ep_on_line

import pathfollow as pf
from problems import rotor6

UNPERTURBED = rotor6.unperturbed_branches()


@pytest.fixture(scope="module")
def mesh():
    return pf.campbell(rotor6.family(), "Omega", (0.0, 8.0))


def test_unperturbed_branches_are_the_lines_of_i5(mesh):
    assert len(mesh.branches) == 12
    matched = []
    for br in mesh.branches:
        assert br.status == "completed" and br.p[0] == 0.0 and br.p[-1] == 8.0
        errors = [np.max(np.abs(br.eigenvalue - line.eigenvalue(br.p))) for line in UNPERTURBED]
        k = int(np.argmin(errors))
        assert errors[k] <= 1e-10, "a branch left its line of (i5)"
        matched.append(k)
    assert sorted(matched) == list(range(12)), "every line of (i5) is followed exactly once"


def test_every_crossing_of_p5_is_located_with_its_signature(mesh):
    expected = []
    for b1, b2 in itertools.combinations(UNPERTURBED, 2):
        node = rotor6.crossing(b1, b2)
        if node is not None and 0.0 <= node[0] <= 8.0:
            expected.append((node[0], node[1], "definite" if b1.alpha * b2.alpha > 0 else "mixed"))
    found = [c for c in mesh.crossings if c.kind == "crossing"]
    assert len(found) == len(expected)
    for Omega0, omega0, signature in expected:
        hits = [c for c in found if abs(c.p - Omega0) <= 1e-9 and abs(c.eigenvalue.imag - omega0) <= 1e-9]
        assert len(hits) == 1, (Omega0, omega0)
        if Omega0 > 0:
            assert hits[0].signature == signature


def test_stiffness_bubbles_converge_to_c5_at_first_order():
    # the mixed-signature crossing of s = 1 forward (eps = +1) with the reflected wave of s = 1 is at Omega = 1, lam
    # = 0;
    # with kappa K1 a divergence bubble opens; its ends approach eq. (c5) with an error O(kappa^2)
    fam = rotor6.family()
    b_fwd = next(b for b in UNPERTURBED if (b.s, b.alpha, b.epsilon) == (1, 1, -1))
    b_ref = next(b for b in UNPERTURBED if (b.s, b.alpha, b.epsilon) == (1, -1, 1))
    Omega0, _ = rotor6.crossing(b_fwd, b_ref)
    s, t, eps, sig, alpha, beta, ws, wt = 1, 1, b_fwd.epsilon, b_ref.epsilon, b_fwd.alpha, b_ref.alpha, 1.0, 1.0
    K = rotor6.K1
    k = lambda i, j: K[i - 1, j - 1]
    root = 2 * np.sqrt(
        (
            (eps * k(2 * s - 1, 2 * t - 1) + sig * k(2 * s, 2 * t)) ** 2
            + (eps * k(2 * s - 1, 2 * t) - sig * k(2 * s, 2 * t - 1)) ** 2
        )
        / (-alpha * beta * ws * wt)
    )
    base = (k(2 * t - 1, 2 * t - 1) + k(2 * t, 2 * t)) / (beta * wt) - (k(2 * s - 1, 2 * s - 1) + k(2 * s, 2 * s)) / (
        alpha * ws
    )
    errors = []
    kappas = np.array([0.04, 0.02, 0.01])
    for kappa in kappas:
        # (c5): kappa = 4 (s eps - t sig)(Omega - Omega0) / (base +- root)  =>  Omega = Omega0 + kappa (base +- root)
        # / (4 (s eps - t sig))
        predicted = sorted(Omega0 + kappa * (base + r) / (4 * (s * eps - t * sig)) for r in (root, -root))
        cd = pf.campbell(fam, "Omega", (Omega0 - 0.3, Omega0 + 0.3), fixed={"kappa": kappa}, window=(-0.9, 0.9))
        ends = sorted(e.p for e in cd.stability_events if e.kind == "divergence")
        ends = [ends[0], ends[-1]]
        errors.append(max(abs(a - b) for a, b in zip(ends, predicted)))
    slope = np.polyfit(np.log(kappas), np.log(errors), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.25)


def test_fig1_rotor_branches_are_eigenpairs_and_pass_six_real_eps():
    fam = rotor6.family()
    cd = pf.campbell(fam, "Omega", (0.0, 2.5), fixed=rotor6.FIG1, window=(-2.5, 2.5))
    assert all(br.status == "completed" for br in cd.branches)
    for br in cd.branches:
        for p, lam, u in zip(br.p, br.eigenvalue, br.eigenvector):
            L = fam.matrix(lam, {"Omega": p, **rotor6.FIG1})
            assert np.linalg.norm(L @ u) <= 1e-10 * np.linalg.norm(L)
    # the six real EPs, each exact (an independent reference: the discriminant of companion eigenvalues) and
    # held by both branches that meet there as one record, listed once among the crossings
    real = [ep for ep in cd.exceptional_points if abs(ep.eigenvalue.imag) <= 1e-9]
    assert len(real) == 6 and all(0.9 <= ep.p <= 2.1 and ep.success and len(ep.branches) == 2 for ep in real)
    for ep in real:
        p_ref, lam_ref = ep_on_line(fam, "Omega", rotor6.FIG1, ep.p, ep.eigenvalue)
        assert abs(ep.p - p_ref) <= 1e-12 * ep.p and abs(ep.eigenvalue - lam_ref) <= 1e-10
        assert all(any(e is ep for e in cd.branches[i].exceptional_points) for i in ep.branches)
    listed = [c for c in cd.crossings if c.kind == "exceptional_point"]
    assert sorted(id(c.ep) for c in listed) == sorted(id(ep) for ep in cd.exceptional_points if len(ep.branches) == 2)


def test_a_window_keeps_the_eps_whose_partner_lies_outside_it():
    # above the real axis alone, each real EP's partner (the conjugate) is outside the window: still recorded
    fam = rotor6.family()
    full = pf.campbell(fam, "Omega", (0.0, 2.5), fixed=rotor6.FIG1, method="arclength", window=(-2.5, 2.5))
    upper = pf.campbell(fam, "Omega", (0.0, 2.5), fixed=rotor6.FIG1, window=(0.0, 2.5))
    assert all(b.eigenvalue[0].imag >= 0 for b in upper.branches)
    expected = sorted(ep.p for ep in full.exceptional_points if abs(ep.eigenvalue.imag) <= 1e-9)
    found = sorted(ep.p for ep in upper.exceptional_points)
    assert len(found) == len(expected) == 6 and np.allclose(found, expected, rtol=1e-12, atol=0)


def test_a_branch_is_never_evaluated_on_another_eigenpair():
    """Between its points a branch is evaluated by Newton from its interpolated eigenpair; where that lands on
    another eigenpair (here: a branch given another branch's eigenvalues with its own eigenvectors), the
    evaluation is an error, not another branch's value in this one's name."""
    cd = pf.campbell(rotor6.family(), "Omega", (0.0, 1.0), fixed=rotor6.FIG1, p_eval=np.linspace(0, 1, 11))
    i = 0  # (lam ~ -4.5i at Omega = 0.5) given the eigenvalues of the branch of lowest frequency (-7.5i)
    j = min(range(len(cd.branches)), key=lambda k: cd.branches[k].eigenvalue[5].imag)
    p = 0.55
    assert abs(cd.eigenpair(i, p)[0] - cd.branches[i].eigenvalue[5]) < 0.5  # (the branch itself evaluates)
    cd.branches[i].eigenvalue = cd.branches[j].eigenvalue.copy()
    with pytest.raises(pf.PathfollowError, match="another eigenpair"):
        cd.eigenpair(i, p)
