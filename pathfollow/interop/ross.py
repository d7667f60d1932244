"""ROSS rotors as pathfollow families (needs ROSS: ``pip install 'pathfollow[ross]'``).

ROSS (the rotordynamics package ``ross-rotordynamics``, 2.3) writes a rotor at spin speed ``Omega``
(rad/s) as ``M(f) q'' + (C(f) + Omega G) q' + K(f) q = 0`` with the bearings' coefficients
evaluated at the frequency ``f = Omega`` (``Rotor.A(speed)``, hence ``run_modal`` and
``run_campbell``, take ``frequency = speed``). :func:`from_ross` turns a ``ross.Rotor`` into a
:class:`~pathfollow.interop.RotorFamily` in ``Omega`` with those matrices, from the rotor's own
``M()``, ``K()``, ``C()`` and ``G()``:

* bearings and seals given without ``frequency`` make ``M``, ``K``, ``C`` constant and the damping
  coefficient ``C + Omega G`` exactly linear in ``Omega`` (exact parameter derivatives);
* bearings with coefficients tabulated over ``frequency`` (ROSS interpolates them: a cubic spline,
  or linear or quadratic through two or three points, extrapolated outside the table) make
  ``M``, ``K`` and ``C`` callables of ``Omega`` (derivatives by central differences of ROSS's
  interpolant; as in ROSS, a speed outside the table extrapolates).

Degrees of freedom: ROSS 2.x elements have six per node, in the order ``x, y, z, alpha, beta,
theta`` (two lateral translations, the axial one, rotations about x and y, torsion about the axis
z), node after node, ``q = (x_0, y_0, z_0, alpha_0, beta_0, theta_0, x_1, ...)``; a point mass
(a bearing's support linked with ``n_link``) adds ``x, y, z`` after the shaft's nodes. The family's
``dofs`` holds these labels ("x_0", "theta_3", ...), as :func:`dof_labels` gives them. ``dofs=
("x", "y", "alpha", "beta")`` keeps the lateral ones only (after checking that the others are not
coupled to them): the model of :mod:`problems.fe_rotor`, whose node order is the same.

Bearings acting on ``x, y`` only (ROSS's default ``kzz = 0``) leave the axial translation and the rotation
about the axis free: the full model then has four eigenvalues at 0 (two rigid-body modes) besides its
axial and torsional modes. With ``dofs=("x", "y", "alpha", "beta")`` they are gone; on the full model,
follow the modes with ``pf.campbell(family, "Omega", span, p_eval=..., n_modes=..., method="track")``
(pathfollow's ``"eig"`` sweep, the default for a dense family, stalls on those zero eigenvalues as of
this writing).

ROSS's speed-dependent terms that a constant-speed model leaves out are left out here too: the
acceleration stiffness ``Ksdt`` (times the angular acceleration) and the synchronous-analysis
mass correction.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import InvalidInputError
from .matrices import RotorFamily

__all__ = ["from_ross", "dof_labels", "ROSS_DOF"]

ROSS_DOF = ("x", "y", "z", "alpha", "beta", "theta")
"""The degrees of freedom of a node of a ROSS 2.x rotor, in their order in ``q``."""


def _check_rotor(rotor) -> None:
    needed = ("M", "K", "C", "G", "ndof", "bearing_elements", "elements")
    missing = [a for a in needed if not hasattr(rotor, a)]
    if missing:
        raise InvalidInputError(
            f"from_ross needs a ross.Rotor (ROSS 2.3, pip install 'pathfollow[ross]'); got "
            f"{type(rotor).__name__}, which has no {missing}"
        )


def dof_labels(rotor) -> tuple[str, ...]:
    """The labels of a ROSS rotor's degrees of freedom in the order of its matrices: ``"x_0", "y_0", "z_0",
    "alpha_0", "beta_0", "theta_0", "x_1", ...`` (the element's DOF name, underscore, node number), read
    from the elements' global DOF indices; an index no element names is ``"q<index>"``."""
    _check_rotor(rotor)
    labels: dict[int, str] = {}
    for element in rotor.elements:
        for label, index in (getattr(element, "dof_global_index", None) or {}).items():
            labels.setdefault(int(index), str(label))
    return tuple(labels.get(i, f"q{i}") for i in range(int(rotor.ndof)))


def _speed_dependent(rotor) -> bool:
    return any(getattr(b, "frequency", None) is not None for b in rotor.bearing_elements)


def _real_speed(Omega) -> float:
    """``Omega`` as a float; complex or symbolic values are refused (ROSS's interpolants would drop an
    imaginary part, so pathfollow's complex-step derivative must fall back to central differences)."""
    if isinstance(Omega, (complex, np.complexfloating)):
        raise TypeError("ROSS's bearing coefficients take a real frequency")
    if not isinstance(Omega, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"ROSS's bearing coefficients take a number, got {type(Omega).__name__}")
    return float(Omega)


def from_ross(
    rotor,
    *,
    dofs: Sequence[str] | None = None,
    sparse: bool = False,
    defaults: Mapping[str, float] | None = None,
    speed_dependent: bool | None = None,
) -> RotorFamily:
    """A ROSS ``Rotor`` as the family ``lam^2 M(Omega) + lam (C(Omega) + Omega G) + K(Omega)`` in ``Omega`` (rad/s).

    Parameters
    ----------
    rotor : ross.Rotor
        Any ROSS 2.x rotor (``ross.MultiRotor`` too): its ``M(frequency)``, ``K(frequency)``,
        ``C(frequency)`` and ``G()`` are the family's matrices, evaluated at ``frequency = Omega``.
    dofs : sequence of str, optional
        Keep only these kinds of DOF (of ``"x", "y", "z", "alpha", "beta", "theta"``), e.g. the
        lateral ``("x", "y", "alpha", "beta")``; an InvalidInputError when a dropped DOF is coupled
        to a kept one. All of ROSS's DOFs by default.
    sparse : bool
        CSR coefficients instead of dense arrays (for large models; ROSS assembles dense).
    defaults : mapping, optional
        The default of ``Omega`` (0 otherwise).
    speed_dependent : bool, optional
        Whether ``M``, ``K``, ``C`` depend on ``Omega``; by default, when a bearing or seal has a
        ``frequency`` table.

    Returns
    -------
    RotorFamily
        With ``dofs`` the labels of the kept DOFs (see :func:`dof_labels`) and ``parts`` the
        matrices at ``Omega = 0`` (``M``, ``K``, ``C``, ``G``).
    """
    _check_rotor(rotor)
    if not isinstance(sparse, (bool, np.bool_)):
        raise InvalidInputError(f"sparse must be True or False, got {sparse!r:.40}")
    labels = dof_labels(rotor)
    n = len(labels)
    varying = _speed_dependent(rotor) if speed_dependent is None else bool(speed_dependent)

    def evaluate(Omega: float):
        try:
            return tuple(np.asarray(A, dtype=float) for A in (rotor.M(Omega), rotor.K(Omega), rotor.C(Omega)))
        except Exception as exc:
            raise InvalidInputError(f"the ROSS rotor's matrices at frequency {Omega:g} rad/s raised {exc!r}") from exc

    M0, K0, C0 = evaluate(0.0)
    G = np.asarray(rotor.G(), dtype=float)
    for name, A in (("M", M0), ("K", K0), ("C", C0), ("G", G)):
        if A.shape != (n, n):
            raise InvalidInputError(f"the ROSS rotor's {name} has shape {A.shape}, but it has {n} DOFs")
        if not np.all(np.isfinite(A)):
            raise InvalidInputError(f"the ROSS rotor's {name} has NaN or inf entries at Omega = 0")

    keep = np.arange(n) if dofs is None else _kept(rotor, dofs, labels, (M0, K0, C0, G), varying, evaluate)
    full = len(keep) == n
    select = (lambda A: A) if full else (lambda A: A[np.ix_(keep, keep)])
    form = (lambda A: sp.csr_matrix(select(A))) if sparse else (lambda A: np.ascontiguousarray(select(A)))
    Gk = form(G)
    M: Any  # M and K: matrices, or functions of Omega
    K: Any
    if varying:

        def mass(Omega=0.0):
            return form(np.asarray(rotor.M(_real_speed(Omega)), dtype=float))

        def stiffness(Omega=0.0):
            return form(np.asarray(rotor.K(_real_speed(Omega)), dtype=float))

        def damping(Omega=0.0):
            Omega = _real_speed(Omega)
            return form(np.asarray(rotor.C(Omega), dtype=float)) + Omega * Gk

        M, K, C = mass, stiffness, damping
    else:
        Ck = form(C0)

        def damping(Omega=0.0):
            return Ck + Omega * Gk

        M, K, C = form(M0), form(K0), damping
    family = RotorFamily(M, C, K, defaults=defaults)
    family.parts = {name: form(A) for name, A in (("M", M0), ("K", K0), ("C", C0), ("G", G))}
    family.dofs = tuple(labels[i] for i in keep)
    return family


def _kept(rotor, dofs, labels: Sequence[str], mats0: tuple, varying: bool, evaluate: Callable) -> np.ndarray:
    """The indices of the DOFs of the kinds ``dofs``; an error where a dropped DOF couples to a kept one (at
    Omega = 0 and, for speed-dependent bearings, where their tables end)."""
    if isinstance(dofs, str) or not all(isinstance(d, str) for d in dofs):
        raise InvalidInputError(
            f"dofs must be a sequence of DOF kinds such as ('x', 'y', 'alpha', 'beta'), got {dofs!r:.60}"
        )
    unknown = [d for d in dofs if d not in ROSS_DOF]
    if unknown:
        raise InvalidInputError(f"dofs has unknown kinds {unknown}; ROSS's are {list(ROSS_DOF)}")
    kinds = [label.rsplit("_", 1)[0] for label in labels]
    keep = np.array([i for i, kind in enumerate(kinds) if kind in dofs], dtype=int)
    drop = np.array([i for i, kind in enumerate(kinds) if kind not in dofs], dtype=int)
    if not len(keep):
        raise InvalidInputError(f"dofs={tuple(dofs)} keeps none of the rotor's DOFs")
    probes = [("at Omega = 0", mats0)]
    if varying:  # also where the bearing tables end
        ends = sorted(
            {
                float(f)
                for b in rotor.bearing_elements
                if getattr(b, "frequency", None) is not None
                for f in (np.min(b.frequency), np.max(b.frequency))
            }
        )
        probes += [(f"at Omega = {f:g}", (*evaluate(f), mats0[3])) for f in ends]
    for where, mats in probes:
        for name, A in zip(("M", "K", "C", "G"), mats):
            block = np.abs(A[np.ix_(keep, drop)]).max(initial=0.0) + np.abs(A[np.ix_(drop, keep)]).max(initial=0.0)
            if block > 1e-12 * max(np.abs(A).max(), 1e-300):
                i, j = np.unravel_index(np.argmax(np.abs(A[np.ix_(keep, drop)])), (len(keep), len(drop)))
                raise InvalidInputError(
                    f"dofs={tuple(dofs)} drops DOFs coupled to kept ones: {name}[{labels[keep[i]]}, "
                    f"{labels[drop[j]]}] = {A[keep[i], drop[j]]:g} {where}; keep them too (dofs=None keeps all)"
                )
    return keep
