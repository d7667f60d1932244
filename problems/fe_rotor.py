"""Finite-element rotor models: Timoshenko shaft elements, rigid disks and linear bearings.

The equations of motion, SI units throughout (m, kg, s, N, rad; ``Omega`` in rad/s):

``M q'' + (C + Omega G) q' + (K + Omega K_c) q = 0``,

``q`` holding four degrees of freedom per node, in the order ``(x, y, alpha, beta)``: the two
lateral displacements and the rotations about the x and y axes (the shaft lies along z and
spins about +z; for small rotations ``dx/dz = beta`` and ``dy/dz = -alpha``). ``M``, ``K`` are
symmetric, ``G`` (gyroscopic) is skew-symmetric, ``C`` holds the bearing damping and the
shaft's internal (rotating) viscous damping ``eta K_shaft``, and ``K_c`` (skew-symmetric) the
circulatory stiffness the internal damping produces in the stationary frame
(``eta`` the material's retardation time, s; zero by default).

Elements follow the textbook formulation of Friswell, Penny, Garvey & Lees, *Dynamics of
Rotating Machines* (Cambridge 2010), ch. 5: the two-node Timoshenko beam with shear
deformation (``phi = 12 E I / (kappa G A L^2)``), translational and rotary inertia and the
gyroscopic matrix; rigid disks (mass, polar and diametral inertia, from geometry or given);
bearings with a full 2 x 2 stiffness and damping acting on ``(x, y)``. Assembly is sparse
(``scipy.sparse``) in O(nnz); shaft element ``i`` joins nodes ``i`` and ``i + 1``.

:meth:`Rotor.family` is the model as a :class:`pathfollow.QuadraticFamily` in the parameters
studies vary:

``Omega`` (rad/s, default 0)
    the spin speed;
``asym`` (default 1)
    multiplies every bearing's ``kyy`` (so isotropic bearings with ``asym = 0.8`` are the
    anisotropic ones of the textbook's Example 5.9.2);
``damping`` (default 1)
    multiplies the bearing damping matrices (the internal damping is not scaled);
``kc`` (N/m, default 0)
    a cross-coupled (circulatory) bearing stiffness, ``kxy += kc``, ``kyx -= kc`` at every bearing
    (``kc > 0``: a tangential force along forward whirl, as from a fluid-film bearing or seal).

Ready-made models: :func:`friswell_5_9_1` (isotropic bearings), :func:`friswell_5_9_2` and
:func:`friswell_5_9_3` (anisotropic), :func:`friswell_5_9_4` (cross-coupled), :func:`friswell_5_9_5`
(damped bearings): the rotor of the textbook's Examples 5.9.1-5.9.5 at its mesh of six elements
(or a refinement of it); :func:`scale_rotor`, the large rotor of ``benchmarks/fe_rotor_scale.py``.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

import pathfollow as pf

__all__ = [
    "Material",
    "STEEL",
    "ShaftElement",
    "Disk",
    "Bearing",
    "Rotor",
    "rotor",
    "uniform_shaft",
    "rpm",
    "textbook_rotor",
    "friswell_5_9_1",
    "friswell_5_9_2",
    "friswell_5_9_3",
    "friswell_5_9_4",
    "friswell_5_9_5",
    "scale_rotor",
    "DOF",
]

DOF = ("x", "y", "alpha", "beta")
"""The degrees of freedom of a node, in their order in ``q``."""


def rpm(speed: float) -> float:
    """A speed in rev/min, in rad/s."""
    return float(speed) * 2 * math.pi / 60


def _number(value, what: str, low: float | None = None, strict: bool = False) -> float:
    """``value`` as a finite float (``> low`` if ``strict``, ``>= low`` otherwise), else InvalidInputError."""
    if isinstance(value, (bool, str, bytes, complex, np.complexfloating)) or not isinstance(
        value, (numbers.Real, np.generic)
    ):
        raise pf.InvalidInputError(f"{what} must be a real number, got {value!r:.60}")
    out = float(value)
    if not math.isfinite(out):
        raise pf.InvalidInputError(f"{what} must be finite, got {out}")
    if low is not None and (out <= low if strict else out < low):
        raise pf.InvalidInputError(f"{what} must be {'>' if strict else '>='} {low:g}, got {out:g}")
    return out


def _node(value, what: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        if isinstance(value, (numbers.Real, np.floating)) and float(value).is_integer():
            value = int(float(value))
        else:
            raise pf.InvalidInputError(f"{what} must be a node number (an integer >= 0), got {value!r:.60}")
    if value < 0:
        raise pf.InvalidInputError(f"{what} must be a node number (an integer >= 0), got {value}")
    return int(value)


# ---------------------------------------------------------------------------------------------- elements
@dataclass(frozen=True)
class Material:
    """An isotropic elastic material: Young's modulus ``E`` and shear modulus ``G`` (Pa), density ``rho``
    (kg/m^3), and the retardation time ``eta`` (s) of the internal viscous damping (0: none)."""

    E: float
    G: float
    rho: float
    eta: float = 0.0

    def __post_init__(self):
        for name in ("E", "G", "rho"):
            object.__setattr__(self, name, _number(getattr(self, name), f"Material.{name}", 0.0, strict=True))
        object.__setattr__(self, "eta", _number(self.eta, "Material.eta (internal damping, s)", 0.0))

    @property
    def poisson(self) -> float:
        """Poisson's ratio ``E / (2 G) - 1``."""
        return self.E / (2 * self.G) - 1


STEEL = Material(E=211e9, G=81.2e9, rho=7810.0)
"""The steel of the textbook's examples (Friswell et al. 2010, Example 5.9.1): E = 211 GPa, G = 81.2 GPa,
rho = 7810 kg/m^3."""


@dataclass(frozen=True)
class ShaftElement:
    """A uniform (hollow) circular Timoshenko beam element of length ``L``, outer and inner diameters
    ``od``, ``id`` (m).

    ``shear``: the shear coefficient ``kappa``, or "cowper" (default; ``6 (1 + nu) (1 + m^2)^2 /
    ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)``, ``m = id / od``, Cowper 1966; for a solid section
    ``6 (1 + nu) / (7 + 6 nu)``), or None: no shear deformation (Euler-Bernoulli). ``rotary_inertia``, ``gyroscopic``:
    include the
    section's rotary inertia and the gyroscopic matrix.
    """

    L: float
    od: float
    id: float = 0.0
    material: Material = STEEL
    shear: float | str | None = "cowper"
    rotary_inertia: bool = True
    gyroscopic: bool = True

    def __post_init__(self):
        object.__setattr__(self, "L", _number(self.L, "ShaftElement length L (m)", 0.0, strict=True))
        object.__setattr__(self, "od", _number(self.od, "ShaftElement outer diameter od (m)", 0.0, strict=True))
        object.__setattr__(self, "id", _number(self.id, "ShaftElement inner diameter id (m)", 0.0))
        if self.id >= self.od:
            raise pf.InvalidInputError(
                f"ShaftElement inner diameter id = {self.id:g} m must be smaller than its "
                f"outer diameter od = {self.od:g} m"
            )
        if not isinstance(self.material, Material):
            raise pf.InvalidInputError(f"ShaftElement material must be a fe_rotor.Material, got {self.material!r:.60}")
        if isinstance(self.shear, str):
            if self.shear != "cowper":
                raise pf.InvalidInputError(
                    f"ShaftElement shear must be a shear coefficient (a number), 'cowper' or None, got {self.shear!r}"
                )
        elif self.shear is not None:
            object.__setattr__(self, "shear", _number(self.shear, "ShaftElement shear coefficient", 0.0, strict=True))

    @property
    def area(self) -> float:
        return math.pi / 4 * (self.od**2 - self.id**2)

    @property
    def inertia(self) -> float:
        """The second moment of area ``I`` (m^4) about a diameter."""
        return math.pi / 64 * (self.od**4 - self.id**4)

    @property
    def mass(self) -> float:
        return self.material.rho * self.area * self.L

    @property
    def kappa(self) -> float | None:
        """The shear coefficient (None without shear deformation)."""
        if self.shear is None or not isinstance(self.shear, str):
            return self.shear
        nu, m2 = self.material.poisson, (self.id / self.od) ** 2
        r = (1 + m2) ** 2
        return 6 * (1 + nu) * r / ((7 + 6 * nu) * r + (20 + 12 * nu) * m2)

    @property
    def phi(self) -> float:
        """The shear parameter ``12 E I / (kappa G A L^2)`` (0 without shear deformation)."""
        kappa = self.kappa
        if kappa is None:
            return 0.0
        return 12 * self.material.E * self.inertia / (kappa * self.material.G * self.area * self.L**2)

    def plane_matrices(self):
        """``(Mt, R, K)`` of one bending plane in the beam's own coordinates ``(w1, theta1, w2, theta2)``,
        ``theta = dw/dz`` (the section's rotation): the translational and the rotary inertia parts of the
        mass matrix, and the stiffness (the standard two-node Timoshenko element, e.g. Friswell et al. 2010, ch. 5)."""
        L, phi = self.L, self.phi
        E, rho, I, A = self.material.E, self.material.rho, self.inertia, self.area
        K = (
            E
            * I
            / ((1 + phi) * L**3)
            * np.array(
                [
                    [12, 6 * L, -12, 6 * L],
                    [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
                    [-12, -6 * L, 12, -6 * L],
                    [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
                ]
            )
        )
        m1, m3 = 312 + 588 * phi + 280 * phi**2, 108 + 252 * phi + 140 * phi**2
        m2, m4 = (44 + 77 * phi + 35 * phi**2) * L, (26 + 63 * phi + 35 * phi**2) * L
        m5, m6 = (8 + 14 * phi + 7 * phi**2) * L**2, -(6 + 14 * phi + 7 * phi**2) * L**2
        Mt = (
            rho
            * A
            * L
            / (840 * (1 + phi) ** 2)
            * np.array([[m1, m2, m3, -m4], [m2, m5, m4, m6], [m3, m4, m1, -m2], [-m4, m6, -m2, m5]])
        )
        r1, r2 = 36.0, (3 - 15 * phi) * L
        r3, r4 = (4 + 5 * phi + 10 * phi**2) * L**2, (-1 - 5 * phi + 5 * phi**2) * L**2
        R = (
            rho
            * I
            / (30 * L * (1 + phi) ** 2)
            * np.array([[r1, r2, -r1, r2], [r2, r3, -r2, r4], [-r1, -r2, r1, -r2], [r2, r4, -r2, r3]])
        )
        return Mt, R, K

    def matrices(self):
        """``(M, K, G, Kc)`` (8 x 8) in the element's node-wise order ``(x1, y1, alpha1, beta1, x2, ...)``:
        mass, stiffness, gyroscopic and the internal damping's circulatory matrix per unit ``eta``."""
        Mt, R, Kp = self.plane_matrices()
        Mp = Mt + R if self.rotary_inertia else Mt
        P = 2 * R if self.gyroscopic else np.zeros((4, 4))  # the section's polar inertia 2 rho I
        # plane coordinates: xz (x1, beta1, x2, beta2), yz (y1, alpha1, y2, alpha2); dy/dz = -alpha, so the yz
        # plane's beam coordinates are S (y1, alpha1, y2, alpha2) with S = diag(1, -1, 1, -1)
        S = np.diag([1.0, -1.0, 1.0, -1.0])
        ix, iy = [0, 3, 4, 7], [1, 2, 5, 6]
        M, K, G, Kc = (np.zeros((8, 8)) for _ in range(4))
        for A, Ap in ((M, Mp), (K, Kp)):
            A[np.ix_(ix, ix)] = Ap
            A[np.ix_(iy, iy)] = S @ Ap @ S
        # gyroscopic: kinetic energy Omega * int 2 rho I alpha' beta dz, alpha = -N_theta S q_y, beta = N_theta q_x
        G[np.ix_(iy, ix)] = -S @ P
        G[np.ix_(ix, iy)] = P @ S
        # internal damping: force -eta K (w' - i Omega w) on w = w_x + i w_y (rotating-frame strain rate)
        Kc[np.ix_(ix, iy)] = Kp @ S
        Kc[np.ix_(iy, ix)] = -S @ Kp
        return M, K, G, Kc


@dataclass(frozen=True)
class Disk:
    """A rigid disk at ``node``: mass ``m`` (kg), polar and diametral moments of inertia ``Ip``, ``Id`` (kg m^2)."""

    node: int
    m: float
    Ip: float
    Id: float

    def __post_init__(self):
        object.__setattr__(self, "node", _node(self.node, "Disk node"))
        object.__setattr__(self, "m", _number(self.m, "Disk mass m (kg)", 0.0))
        object.__setattr__(self, "Ip", _number(self.Ip, "Disk polar inertia Ip (kg m^2)", 0.0))
        object.__setattr__(self, "Id", _number(self.Id, "Disk diametral inertia Id (kg m^2)", 0.0))

    @classmethod
    def from_geometry(cls, node: int, od: float, id: float, width: float, rho: float = STEEL.rho) -> Disk:
        """A uniform annular disk of outer and inner diameters ``od``, ``id`` and thickness ``width`` (m),
        density ``rho`` (kg/m^3, steel by default): ``m = rho pi width (od^2 - id^2) / 4``,
        ``Ip = m (od^2 + id^2) / 8``, ``Id = Ip / 2 + m width^2 / 12``."""
        od = _number(od, "Disk outer diameter od (m)", 0.0, strict=True)
        id = _number(id, "Disk inner diameter id (m)", 0.0)
        width = _number(width, "Disk thickness width (m)", 0.0, strict=True)
        rho = _number(rho, "Disk density rho (kg/m^3)", 0.0, strict=True)
        if id >= od:
            raise pf.InvalidInputError(
                f"Disk inner diameter id = {id:g} m must be smaller than its outer diameter od = {od:g} m"
            )
        m = rho * math.pi * width * (od**2 - id**2) / 4
        Ip = m * (od**2 + id**2) / 8
        return cls(node, m, Ip, Ip / 2 + m * width**2 / 12)


@dataclass(frozen=True)
class Bearing:
    """A linear bearing at ``node`` acting on ``(x, y)``: force ``-[[kxx, kxy], [kyx, kyy]] (x, y) -
    [[cxx, cxy], [cyx, cyy]] (x', y')`` (N/m, N s/m); ``kyy`` defaults to ``kxx`` and ``cyy`` to ``cxx``."""

    node: int
    kxx: float
    kyy: float | None = None
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float | None = None
    cxy: float = 0.0
    cyx: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "node", _node(self.node, "Bearing node"))
        if self.kyy is None:
            object.__setattr__(self, "kyy", self.kxx)
        if self.cyy is None:
            object.__setattr__(self, "cyy", self.cxx)
        for name in ("kxx", "kyy", "cxx", "cyy"):
            unit = "N/m" if name[0] == "k" else "N s/m"
            object.__setattr__(self, name, _number(getattr(self, name), f"Bearing {name} ({unit})", 0.0))
        for name in ("kxy", "kyx", "cxy", "cyx"):
            unit = "N/m" if name[0] == "k" else "N s/m"
            object.__setattr__(self, name, _number(getattr(self, name), f"Bearing {name} ({unit})"))

    @property
    def stiffness(self) -> np.ndarray:
        return np.array([[self.kxx, self.kxy], [self.kyx, self.kyy]])

    @property
    def damping(self) -> np.ndarray:
        return np.array([[self.cxx, self.cxy], [self.cyx, self.cyy]])


# ---------------------------------------------------------------------------------------------- assembly
class _Triplets:
    """COO triplets of a sparse ``n x n`` matrix, summed into CSR (O(nnz))."""

    def __init__(self):
        self.rows, self.cols, self.vals = [], [], []

    def add(self, offset: int, pattern: tuple[np.ndarray, np.ndarray, np.ndarray], scale: float = 1.0):
        """Add a block given by its nonzero pattern ``(r, c, v)`` at rows and columns ``offset + r``, ``offset + c``."""
        r, c, v = pattern
        self.rows.append(offset + r)
        self.cols.append(offset + c)
        self.vals.append(v if scale == 1.0 else scale * v)

    def csr(self, n: int) -> sp.csr_matrix:
        if not self.rows:
            return sp.csr_matrix((n, n))
        A = sp.coo_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))), shape=(n, n)
        ).tocsr()  # duplicates summed
        A.eliminate_zeros()  # (e.g. the x-beta couplings of equal neighbours cancel at their common node)
        return A


def _pattern(block: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r, c = np.nonzero(block)
    return r, c, block[r, c]


@functools.lru_cache(maxsize=256)
def _element_patterns(element: ShaftElement):
    """The nonzero patterns of an element's ``(M, K, G, Kc)``, once per distinct element (a uniform mesh
    repeats one)."""
    return tuple(_pattern(A) for A in element.matrices())


@dataclass(frozen=True, eq=False)
class Rotor:
    """An assembled rotor: sparse CSR matrices of size ``ndof = 4 (elements + 1)``.

    ``M`` mass; ``K`` stiffness of the shaft and of the bearings without their ``kyy``, which is
    ``K_yy`` (scaled by ``asym``); ``K_cross`` the unit cross-coupling (+1 at ``(x, y)``, -1 at
    ``(y, x)`` of every bearing node; scaled by ``kc``); ``C`` the bearing damping (scaled by
    ``damping``); ``C_internal = eta K_shaft``; ``G`` gyroscopic; ``K_c`` the internal damping's
    circulatory matrix (times ``Omega``). ``positions``: the nodes' axial positions (m).
    """

    shaft: tuple[ShaftElement, ...]
    disks: tuple[Disk, ...]
    bearings: tuple[Bearing, ...]
    M: sp.csr_matrix
    K: sp.csr_matrix
    K_yy: sp.csr_matrix
    K_cross: sp.csr_matrix
    C: sp.csr_matrix
    C_internal: sp.csr_matrix
    G: sp.csr_matrix
    K_c: sp.csr_matrix
    positions: np.ndarray

    @property
    def ndof(self) -> int:
        return self.M.shape[0]

    @property
    def n_nodes(self) -> int:
        return len(self.positions)

    @property
    def mass(self) -> float:
        """The total mass (kg) of the shaft and the disks."""
        return sum(e.mass for e in self.shaft) + sum(d.m for d in self.disks)

    def dof(self, node: int, which: str) -> int:
        """The index in ``q`` of ``which`` ("x", "y", "alpha" or "beta") at ``node``."""
        if which not in DOF:
            raise pf.InvalidInputError(f"which must be one of {DOF}, got {which!r}")
        node = _node(node, "node")
        if node >= self.n_nodes:
            raise pf.InvalidInputError(f"node {node} is not on the rotor (nodes 0..{self.n_nodes - 1})")
        return 4 * node + DOF.index(which)

    @property
    def lateral_pairs(self) -> list[tuple[int, int]]:
        """The ``(x, y)`` indices of every node, for :meth:`pathfollow.EigenBranch.whirl`."""
        return [(self.dof(k, "x"), self.dof(k, "y")) for k in range(self.n_nodes)]

    def matrices(self, Omega: float = 0.0, asym: float = 1.0, damping: float = 1.0, kc: float = 0.0):
        """``(M, C, K)`` (sparse CSR) of ``M q'' + C q' + K q = 0`` at the given parameter values."""
        C = damping * self.C + self.C_internal + Omega * self.G
        K = self.K + asym * self.K_yy + kc * self.K_cross + Omega * self.K_c
        return self.M, C.tocsr(), K.tocsr()

    def family(self, sparse: bool = True, defaults=None) -> pf.QuadraticFamily:
        """The rotor as a :class:`pathfollow.QuadraticFamily` in ``Omega, asym, damping, kc``.

        ``sparse=False`` gives dense coefficient callables (for ``pf.campbell(..., method="eig")`` on
        small models); ``defaults`` overrides the parameters' defaults (``Omega = 0, asym = 1,
        damping = 1, kc = 0``)."""
        if sparse:
            M, C0, Ci, G = self.M, self.C, self.C_internal, self.G
            K0, Kyy, Kx, Kc = self.K, self.K_yy, self.K_cross, self.K_c
        else:
            M, C0, Ci, G, K0, Kyy, Kx, Kc = (
                A.toarray()
                for A in (self.M, self.C, self.C_internal, self.G, self.K, self.K_yy, self.K_cross, self.K_c)
            )

        # (linear in each parameter: exact derivatives, and a sparse evaluation is one pass over the entries)
        damping_matrix = pf.Linear(Ci, {"Omega": G, "damping": C0}, {"Omega": 0.0, "damping": 1.0})
        stiffness_matrix = pf.Linear(K0, {"Omega": Kc, "asym": Kyy, "kc": Kx}, {"Omega": 0.0, "asym": 1.0, "kc": 0.0})
        return pf.QuadraticFamily(M, damping_matrix, stiffness_matrix, defaults=defaults)


def rotor(
    shaft_elements: Sequence[ShaftElement], disks: Sequence[Disk] = (), bearings: Sequence[Bearing] = ()
) -> Rotor:
    """Assemble a rotor: shaft element ``i`` joins nodes ``i`` and ``i + 1`` (nodes ``0 .. len(shaft_elements)``);
    disks and bearings sit at nodes. Several disks or bearings may share a node (they add)."""
    shaft_elements, disks, bearings = tuple(shaft_elements), tuple(disks), tuple(bearings)
    if not shaft_elements:
        raise pf.InvalidInputError("a rotor needs at least one shaft element")
    for what, items, kind in (
        ("shaft_elements", shaft_elements, ShaftElement),
        ("disks", disks, Disk),
        ("bearings", bearings, Bearing),
    ):
        for i, item in enumerate(items):
            if not isinstance(item, kind):
                raise pf.InvalidInputError(f"{what}[{i}] must be a fe_rotor.{kind.__name__}, got {item!r:.60}")
    n_nodes = len(shaft_elements) + 1
    placed: tuple[tuple[str, Sequence[Disk | Bearing]], ...] = (("disk", disks), ("bearing", bearings))
    for what, at_nodes in placed:
        for i, item in enumerate(at_nodes):
            if item.node >= n_nodes:
                raise pf.InvalidInputError(
                    f"{what} {i} is at node {item.node}, but the shaft's nodes are "
                    f"0..{n_nodes - 1} ({len(shaft_elements)} elements)"
                )
    n = 4 * n_nodes
    M, K, Kyy, Kx, C, Ci, G, Kc = (_Triplets() for _ in range(8))
    for i, e in enumerate(shaft_elements):
        Me, Ke, Ge, Kce = _element_patterns(e)
        M.add(4 * i, Me)
        K.add(4 * i, Ke)
        G.add(4 * i, Ge)
        if e.material.eta:
            Ci.add(4 * i, Ke, e.material.eta)
            Kc.add(4 * i, Kce, e.material.eta)
    for d in disks:
        M.add(4 * d.node, _pattern(np.diag([d.m, d.m, d.Id, d.Id])))
        G.add(4 * d.node, (np.array([2, 3]), np.array([3, 2]), np.array([d.Ip, -d.Ip])))  # G[alpha, beta] = Ip
    for b in bearings:
        k = b.stiffness
        K.add(4 * b.node, _pattern(np.array([[k[0, 0], k[0, 1]], [k[1, 0], 0.0]])))
        Kyy.add(4 * b.node, _pattern(np.array([[0.0, 0.0], [0.0, k[1, 1]]])))
        Kx.add(4 * b.node, (np.array([0, 1]), np.array([1, 0]), np.array([1.0, -1.0])))
        C.add(4 * b.node, _pattern(b.damping))
    positions = np.concatenate([[0.0], np.cumsum([e.L for e in shaft_elements])])
    return Rotor(
        shaft_elements,
        disks,
        bearings,
        M.csr(n),
        K.csr(n),
        Kyy.csr(n),
        Kx.csr(n),
        C.csr(n),
        Ci.csr(n),
        G.csr(n),
        Kc.csr(n),
        positions,
    )


def uniform_shaft(
    length: float, n_elements: int, od: float, id: float = 0.0, material: Material = STEEL, **options
) -> list[ShaftElement]:
    """``n_elements`` equal elements of a uniform shaft of ``length`` (m); ``options`` as :class:`ShaftElement`."""
    length = _number(length, "shaft length (m)", 0.0, strict=True)
    if isinstance(n_elements, bool) or not isinstance(n_elements, (numbers.Integral, np.integer)) or n_elements < 1:
        raise pf.InvalidInputError(f"n_elements must be a positive integer, got {n_elements!r:.60}")
    return [ShaftElement(length / n_elements, od, id, material, **options) for _ in range(int(n_elements))]


# ---------------------------------------------------------------------------------------------- textbook examples
def textbook_rotor(
    kxx: float = 1e6,
    kyy: float | None = None,
    cxx: float = 0.0,
    cyy: float | None = None,
    kxy: float = 0.0,
    kyx: float = 0.0,
    n_elements: int = 6,
    material: Material = STEEL,
) -> Rotor:
    """The rotor of Friswell et al. (2010), Example 5.9.1 and its variants 5.9.2-5.9.5: a 1.5 m steel shaft of
    50 mm diameter, disks 70 mm thick of diameters 280 mm and 350 mm (bore 50 mm) at 0.5 m and 1 m, and
    identical bearings at the two ends acting on the displacements only.

    ``n_elements`` Timoshenko elements (the textbook's mesh: 6; a multiple of 3 puts nodes at the disks)."""
    if (
        isinstance(n_elements, bool)
        or not isinstance(n_elements, (numbers.Integral, np.integer))
        or n_elements < 3
        or n_elements % 3
    ):
        raise pf.InvalidInputError(
            f"n_elements must be a positive multiple of 3 (nodes at the disks), got {n_elements!r}"
        )
    n = int(n_elements)
    shaft = uniform_shaft(1.5, n, 0.05, 0.0, material)
    disks = [
        Disk.from_geometry(n // 3, 0.28, 0.05, 0.07, material.rho),
        Disk.from_geometry(2 * n // 3, 0.35, 0.05, 0.07, material.rho),
    ]
    bearings = [Bearing(node, kxx, kyy, kxy, kyx, cxx, cyy) for node in (0, n)]
    return rotor(shaft, disks, bearings)


def friswell_5_9_1(n_elements: int = 6) -> Rotor:
    """Example 5.9.1: isotropic undamped bearings, 1 MN/m."""
    return textbook_rotor(1e6, 1e6, n_elements=n_elements)


def friswell_5_9_2(n_elements: int = 6) -> Rotor:
    """Example 5.9.2: anisotropic undamped bearings, kxx = 1 MN/m, kyy = 0.8 MN/m."""
    return textbook_rotor(1e6, 0.8e6, n_elements=n_elements)


def friswell_5_9_3(n_elements: int = 6) -> Rotor:
    """Example 5.9.3 (mixed modes): anisotropic undamped bearings, kxx = 1 MN/m, kyy = 0.2 MN/m."""
    return textbook_rotor(1e6, 0.2e6, n_elements=n_elements)


def friswell_5_9_4(n_elements: int = 6) -> Rotor:
    """Example 5.9.4 (cross-coupling in the bearings): kxx = kyy = 1 MN/m and kxy = kyx = 0.5 MN/m.

    The symmetric reading of the example's "cross-coupling stiffnesses of 0.5 MN/m": it reproduces the
    frequencies pinned for this example in ROSS's test suite (see tests/test_fe_rotor.py). A circulatory
    coupling ``kxy = -kyx`` is the family's parameter ``kc`` instead."""
    return textbook_rotor(1e6, 1e6, kxy=0.5e6, kyx=0.5e6, n_elements=n_elements)


def friswell_5_9_5(n_elements: int = 6) -> Rotor:
    """Example 5.9.5: isotropic damped bearings, k = 1 MN/m and c = 3 kN s/m in x and y."""
    return textbook_rotor(1e6, 1e6, 3e3, 3e3, n_elements=n_elements)


SCALE_DISKS = ((1.2, 0.9, 0.12), (2.6, 1.1, 0.1), (4.0, 1.0, 0.1), (5.6, 0.8, 0.1))
"""The disks of :func:`scale_rotor`: axial position, outer diameter and thickness (m); bore 200 mm."""

SCALE_BEARINGS = (0.3, 3.3, 5.1)
"""The axial positions (m) of :func:`scale_rotor`'s bearings."""


def scale_rotor(n_elements: int = 4999, kxx: float = 5e8, cxx: float = 2e5) -> Rotor:
    """A long rotor for studies at scale: a 6 m steel shaft of 200 mm diameter on ``n_elements`` equal
    Timoshenko elements (the default 4,999: 20,000 DOF), four disks of 0.8-1.1 m (:data:`SCALE_DISKS`), and
    three isotropic bearings (:data:`SCALE_BEARINGS`) of stiffness ``kxx`` (N/m) and damping ``cxx`` (N s/m)
    (``asym`` of the family makes them anisotropic). Each element ends on a node nearest a disk or bearing.

    Its lowest modes: four bending doublets near 193, 307, 507 and 531 rad/s and a disk mode near 1,100 rad/s
    at rest, whose backward whirl falls steeply with speed; on isotropic undamped bearings the first mode's
    forward whirl crosses the second's backward whirl near 1,030-1,060 rad/s (with the mesh; a DP of the Campbell
    diagram)."""
    node = lambda z: int(round(z / 6.0 * n_elements))
    disks = [Disk.from_geometry(node(z), od, 0.2, width) for z, od, width in SCALE_DISKS]
    bearings = [Bearing(node(z), kxx, cxx=cxx) for z in SCALE_BEARINGS]
    return rotor(uniform_shaft(6.0, n_elements, 0.2), disks, bearings)
