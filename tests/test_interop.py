"""Rotor models from elsewhere (pathfollow.interop): constant matrices from arrays and files, and ROSS rotors.

The file round trips write the matrices of problems.fe_rotor's textbook rotors with numpy and scipy.io
themselves (not with pathfollow's writer), read them back with load_rotor and compare every eigenvalue,
from scipy eig of the companion matrix, with those of the rotor's own matrices at a few speeds.

The ROSS tests (skipped where ROSS is absent; pip install 'pathfollow[ross]') compare from_ross's family
with ROSS's own Rotor.M/K/C/G, pathfollow's Campbell diagram with ROSS's run_campbell, and ROSS's model of
Friswell's Example 5.9.1 with problems.fe_rotor's.
"""

import numpy as np
import pytest
import scipy.io
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from pathfollow.interop import NAMES, RotorFamily, load_rotor, read_rotor_matrices, rotor_family, save_rotor
from problems import fe_rotor as fr

OMEGA_4000 = 4000 * 2 * np.pi / 60
SPEEDS = (0.0, 150.0, OMEGA_4000)
LATERAL = ("x", "y", "alpha", "beta")


def dense(A):
    return A.toarray() if sp.issparse(A) else np.asarray(A)


def companion(M, C, K):
    """Every eigenvalue of ``lam^2 M + lam C + K``: scipy eig of the companion matrix."""
    M, C, K = dense(M), dense(C), dense(K)
    n = len(M)
    return sla.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))


def family_eigenvalues(family, **values):
    K, C, M = family.matrices(family.resolve(values))
    return companion(M, C, K)


def assert_same_spectrum(a, b, rtol=1e-9):
    """``a`` and ``b`` are the same multiset of eigenvalues (matched one to one), to ``rtol`` of the largest."""
    assert len(a) == len(b)
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    assert cost[rows, cols].max() <= rtol * np.abs(b).max()


def model(name):
    """The matrices (M, K, C, G, Kc) of a textbook rotor, fe_rotor's parameters at their defaults."""
    if name == "5.9.1":  # undamped, gyroscopic
        rotor = fr.friswell_5_9_1()
    elif name == "5.9.5":  # damped bearings
        rotor = fr.friswell_5_9_5()
    else:  # anisotropic, cross-coupled and damped bearings, internal damping: non-symmetric K, circulatory Kc
        import dataclasses

        rotor = fr.textbook_rotor(
            1e6, 0.8e6, cxx=3e3, kxy=2e5, kyx=-1e5, material=dataclasses.replace(fr.STEEL, eta=1e-4)
        )
    mats = {"M": rotor.M, "K": rotor.K + rotor.K_yy, "C": rotor.C + rotor.C_internal, "G": rotor.G}
    if rotor.K_c.nnz:
        mats["Kc"] = rotor.K_c
    return rotor, mats


def assert_reproduces(family, rotor, speeds=SPEEDS):
    for Omega in speeds:
        assert_same_spectrum(family_eigenvalues(family, Omega=Omega), companion(*rotor.matrices(Omega=Omega)))


# ---------------------------------------------------------------------------------------------- rotor_family
@pytest.mark.parametrize("name", ["5.9.1", "5.9.5", "coupled"])
def test_rotor_family_reproduces_the_fe_rotor(name):
    rotor, mats = model(name)
    symmetric = ("M",) if name == "coupled" else ("M", "K")
    sparse_family = rotor_family(**mats, symmetric=symmetric)
    dense_family = rotor_family(**{k: A.toarray() for k, A in mats.items()}, symmetric=symmetric)
    assert isinstance(sparse_family, pf.QuadraticFamily) and isinstance(sparse_family, RotorFamily)
    assert sparse_family.sparse and not dense_family.sparse  # a sparse model stays sparse, a dense one dense
    assert sparse_family.params == dense_family.params == ("Omega",)
    assert all(sp.issparse(A) for A in sparse_family.matrices({"Omega": 1.0}))
    assert not any(sp.issparse(A) for A in dense_family.matrices({"Omega": 1.0}))
    for family in (sparse_family, dense_family):
        assert_reproduces(family, rotor)
        # the Omega derivative is exact: lam G + Kc
        lam, values = 2.0 + 300j, {"Omega": 100.0}
        want = lam * rotor.G.toarray() + rotor.K_c.toarray()
        assert np.allclose(dense(family.dparam("Omega", lam, values)), want, rtol=0, atol=1e-12 * np.abs(want).max())
    assert sparse_family.parts.keys() == mats.keys()


def test_rotor_family_campbell_matches_the_fe_rotor_family():
    rotor, mats = model("5.9.5")
    p = np.linspace(0.0, OMEGA_4000, 5)
    ours = pf.campbell(rotor.family(sparse=False), "Omega", (0.0, OMEGA_4000), p_eval=p)
    loaded = pf.campbell(
        rotor_family(**{k: A.toarray() for k, A in mats.items()}), "Omega", (0.0, OMEGA_4000), p_eval=p
    )
    assert ours.success and loaded.success and len(ours.branches) == len(loaded.branches) == 2 * rotor.ndof
    for k in range(len(p)):
        assert_same_spectrum(
            np.array([br.eigenvalue[k] for br in loaded.branches]),
            np.array([br.eigenvalue[k] for br in ours.branches]),
            rtol=1e-10,
        )


def test_rotor_family_optional_parts_and_damping_scale():
    rotor, mats = model("5.9.5")
    only = rotor_family(mats["M"], mats["K"])  # no C, G: a family in Omega all the same, with flat lines
    assert only.params == ("Omega",) and only.is_gyroscopic({"Omega": 0.0})
    assert_same_spectrum(family_eigenvalues(only, Omega=300.0), companion(mats["M"], 0 * mats["M"], mats["K"]))
    scaled = rotor_family(**mats, scale_damping=True, defaults={"Omega": 50.0})
    assert scaled.params == ("Omega", "damping") and scaled.defaults == {"Omega": 50.0, "damping": 1.0}
    for damping in (0.0, 0.5, 2.0):
        assert_same_spectrum(
            family_eigenvalues(scaled, Omega=200.0, damping=damping),
            companion(*rotor.matrices(Omega=200.0, damping=damping)),
        )
    gyroscopic = rotor_family(**model("5.9.1")[1])
    assert gyroscopic.is_gyroscopic({"Omega": 300.0})
    labelled = rotor_family(**mats, dofs=[f"{d}_{i}" for i in range(rotor.n_nodes) for d in fr.DOF])
    assert labelled.dofs[:5] == ("x_0", "y_0", "alpha_0", "beta_0", "x_1")


# ---------------------------------------------------------------------------------------------- files
def write_npz(tmp_path, mats):
    path = tmp_path / "rotor.npz"
    np.savez(path, **{k: A.toarray() for k, A in mats.items()})
    return path


def write_mtx_dir(tmp_path, mats):  # sparse, coordinate format
    for k, A in mats.items():
        scipy.io.mmwrite(str(tmp_path / f"{k}.mtx"), A, precision=17)
    return tmp_path


def write_mtx_dense_mapping(tmp_path, mats):  # dense, array format, files named freely
    paths = {}
    for k, A in mats.items():
        paths[k] = tmp_path / f"rotor_{k.lower()}.mtx"
        scipy.io.mmwrite(str(paths[k]), A.toarray(), precision=17)
    return paths


def write_mat_sparse(tmp_path, mats):  # as MATLAB's sparse matrices
    path = tmp_path / "rotor.mat"
    scipy.io.savemat(str(path), {k: sp.csc_matrix(A) for k, A in mats.items()})
    return path


def write_mat_dense(tmp_path, mats):
    path = tmp_path / "rotor.mat"
    scipy.io.savemat(str(path), {k: A.toarray() for k, A in mats.items()})
    return path


def write_mat_struct(tmp_path, mats):  # one struct variable holding the matrices as fields
    path = tmp_path / "rotor.mat"
    scipy.io.savemat(str(path), {"rotor": {k: A.toarray() for k, A in mats.items()}})
    return path


def write_npy_npz_dir(tmp_path, mats):  # numpy.save (dense) and scipy.sparse.save_npz, one file each
    for k, A in mats.items():
        if k in ("M", "G"):
            np.save(tmp_path / f"{k}.npy", A.toarray())
        else:
            sp.save_npz(tmp_path / f"{k}.npz", sp.csr_matrix(A))
    return tmp_path


WRITERS = {
    "npz": (write_npz, False),
    "mtx-dir": (write_mtx_dir, True),
    "mtx-dense-map": (write_mtx_dense_mapping, False),
    "mat-sparse": (write_mat_sparse, True),
    "mat-dense": (write_mat_dense, False),
    "mat-struct": (write_mat_struct, False),
    "npy-npz-dir": (write_npy_npz_dir, True),
}


@pytest.mark.parametrize("fmt", list(WRITERS))
@pytest.mark.parametrize("name", ["5.9.1", "5.9.5", "coupled"])
def test_file_round_trip(tmp_path, fmt, name):
    rotor, mats = model(name)
    write, sparse = WRITERS[fmt]
    source = write(tmp_path, mats)
    symmetric = ("M",) if name == "coupled" else ("M", "K")
    family = load_rotor(source, symmetric=symmetric)
    assert family.sparse == sparse  # sparse in the file: sparse here
    assert set(family.parts) == set(mats)
    for k, A in family.parts.items():  # written with 17 digits or in binary: the same numbers
        assert np.array_equal(dense(A), mats[k].toarray())
    assert_reproduces(family, rotor)


def test_save_rotor_round_trip(tmp_path):
    rotor, mats = model("coupled")
    for target, sparse in (("a.npz", False), ("b.mat", True), ("c", True)):
        path = save_rotor(tmp_path / target, **mats)
        read = read_rotor_matrices(path)
        assert set(read) == set(mats) and all(np.array_equal(dense(read[k]), mats[k].toarray()) for k in mats)
        assert load_rotor(path, symmetric=("M",)).sparse == sparse


def test_keys_case_and_extra_variables(tmp_path):
    rotor, mats = model("5.9.5")
    path = tmp_path / "model.mat"
    scipy.io.savemat(
        str(path), {"Mass": mats["M"], "Stiff": mats["K"], "c": mats["C"], "g": mats["G"], "nodes": np.arange(7.0)}
    )
    with pytest.raises(pf.InvalidInputError, match=r"has no M and no K"):
        load_rotor(path)
    with pytest.raises(pf.InvalidInputError, match=r"\['nodes'\], which is not one of the matrices"):
        load_rotor(path, keys={"M": "Mass", "K": "Stiff"})
    family = load_rotor(path, keys={"M": "Mass", "K": "Stiff"}, extra="ignore")  # c, g: matched ignoring case
    assert set(family.parts) == {"M", "K", "C", "G"}
    assert_reproduces(family, rotor)
    # a directory's other files are not looked at
    (tmp_path / "dir").mkdir()
    write_mtx_dir(tmp_path / "dir", mats)
    (tmp_path / "dir" / "README.txt").write_text("rotor matrices")
    assert_reproduces(load_rotor(tmp_path / "dir"), rotor)


def v73_file(path):
    """A file with the header of a MATLAB v7.3 (HDF5) .mat file."""
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan  1 00:00:00 2024 HDF5 schema 1.00 ."
    path.write_bytes(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02" + b"IM" + b"\0" * 512)
    return path


def bad_file_cases():
    rotor, mats = model("5.9.5")
    M, K = mats["M"].toarray(), mats["K"].toarray()

    def npz(**arrays):
        return lambda p: np.savez(p / "m.npz", **arrays) or p / "m.npz"

    def mtx_dir(names):
        def make(p):
            for name in names:
                if name.endswith(".npy"):
                    np.save(p / name, M)
                else:
                    scipy.io.mmwrite(str(p / name), mats["M"])
            return p

        return make

    def written(name, content, result=None):
        def make(p):
            (p / name).write_bytes(content)
            return result(p) if result else p / name

        return make

    def sparse_single(p):
        sp.save_npz(p / "K.npz", mats["K"])
        return p / "K.npz"

    return [
        (npz(M=M), {}, r"has no K \(stiffness\); it has \['M'\]"),
        (npz(M=M, K=K, Kx=K), {}, r"has \['Kx'\], which is not one of the matrices"),
        (npz(M=M, K=K, kc=K, KC=K), {}, r"has \['kc', 'KC'\], which differ only in case; map one of them"),
        (
            npz(M=M, K=K, k=K),
            {},
            r"has \['k'\], which is not one of the matrices .*\(keys=\{'C': 'k'\} reads C from 'k'\)",
        ),
        (npz(M=M, K=K), {"keys": {"C": "Damp"}}, r"keys maps 'C' to 'Damp', but .* has no 'Damp'"),
        (npz(M=M, K=K), {"keys": {"D": "Damp"}}, r"keys maps unknown matrices \['D'\]"),
        (
            npz(M=M, K=K[:-1, :-1]),
            {},
            r"the matrices must all have the shape of M \(28, 28\); got M \(28, 28\), K \(27, 27\)",
        ),
        (
            npz(M=M, K=K[:, :-1]),
            {},
            r"K \(the stiffness matrix\) must be a non-empty square matrix, got shape \(28, 27\)",
        ),
        (npz(M=M, K=K, G=np.eye(28)), {}, r"G \(the gyroscopic matrix\) is not skew-symmetric"),
        (npz(M=M + np.triu(M, 1), K=K), {}, r"M \(the mass matrix\) is not symmetric: max \|M - M\^T\|"),
        (
            npz(M=M, K=np.where(np.eye(28) > 0, np.nan, K)),
            {},
            r"K \(the stiffness matrix\) has a non-finite entry \(nan\) at row 0",
        ),
        (npz(M=M.astype(complex) + 1j * np.eye(28), K=K), {}, r"M \(the mass matrix\) has complex entries"),
        (npz(M=np.array(["a"]), K=K), {}, r"M \(the mass matrix\) must hold real numbers, got entries of dtype <U1"),
        (npz(M=M, K=K), {"extra": "warn"}, r"extra must be 'error' or 'ignore'"),
        (npz(M=M, K=K), {"damping": True}, r"load_rotor got unknown options \['damping'\]"),
        (sparse_single, {}, r"is a single scipy.sparse matrix \(scipy.sparse.save_npz\), not a rotor model"),
        (lambda p: v73_file(p / "m.mat"), {}, r"MATLAB v7.3 \(HDF5\) file, which scipy.io.loadmat does not read"),
        (written("m.mat", b"not a mat file"), {}, r"cannot read .* as a MATLAB .mat file"),
        (written("m.npz", b"not a zip"), {}, r"cannot read .*m.npz"),
        (lambda p: p / "missing.npz", {}, r"no file or directory .*missing.npz"),
        (written("K.mtx", b"x"), {}, r"for one MatrixMarket file per matrix pass their directory"),
        (written("m.h5", b"x"), {}, r"a rotor model is read from a .npz archive, a .mat"),
        (lambda p: p, {}, r"has no matrix files"),
        (mtx_dir(["M.mtx", "K.mtx", "M.npy"]), {}, r"has two files for 'M': M.mtx and M.npy"),
        (mtx_dir(["M.mtx"]), {}, r"has no K \(stiffness\)"),
        (mtx_dir(["M.mtx", "K.mtx", "Kd.mtx"]), {}, r"has \['Kd'\], which is not one of the matrices"),
        (lambda p: {"M": p / "M.mtx"}, {}, r"the mapping has no K"),
        (lambda p: {"M": p / "M.mtx", "K": p / "K.mtx", "Q": p / "Q.mtx"}, {}, r"the mapping has keys \['Q'\]"),
        (lambda p: {"M": M, "K": K}, {}, r"the mapping's 'M' must be a file path"),
        (lambda p: {"M": p / "M.mtx", "K": p / "K.mtx"}, {}, r"M: no file .*M.mtx"),
        (
            written("M.txt", b"1", lambda p: {"M": p / "M.txt", "K": p / "M.txt"}),
            {},
            r"M: .*M.txt is not a matrix file this reader knows",
        ),
        (
            written("M.mtx", b"garbage", lambda p: {"M": p / "M.mtx", "K": p / "M.mtx"}),
            {},
            r"M: cannot read .*M.mtx as a .mtx file",
        ),
        (lambda p: 42, {}, r"source must be a path \(a .npz, a .mat, a directory of .mtx files\) or a mapping"),
    ]


@pytest.mark.parametrize("make, options, message", bad_file_cases())
def test_bad_files_raise_invalid_input_error(tmp_path, make, options, message):
    source = make(tmp_path)
    with pytest.raises(pf.InvalidInputError, match=message):
        load_rotor(source, **options)


@pytest.mark.parametrize(
    "build, message",
    [
        (
            lambda M, K: rotor_family(M, lambda Omega: K),
            r"K \(the stiffness matrix\) must be a constant matrix, got the callable",
        ),
        (
            lambda M, K: rotor_family(M, K, C=np.zeros((3, 3))),
            r"must all have the shape of M \(28, 28\); got M \(28, 28\), K \(28, 28\), C \(3, 3\)",
        ),
        (lambda M, K: rotor_family(M, K, symmetric="M"), r"symmetric must be a sequence of matrix names"),
        (lambda M, K: rotor_family(M, K, skew_symmetric=("H",)), r"skew_symmetric names unknown matrices \['H'\]"),
        (lambda M, K: rotor_family(M, K, tol=-1.0), r"tol must be a finite number >= 0"),
        (
            lambda M, K: rotor_family(M, K + np.triu(K, 1)),
            r"K \(the stiffness matrix\) is not symmetric: .*leave 'K' out of symmetric=",
        ),
        (lambda M, K: rotor_family(M, K, dofs=["x"]), r"dofs must name each of the 28 degrees of freedom"),
        (lambda M, K: rotor_family(M, K, defaults={"speed": 1.0}), r"unknown parameter"),
        (
            lambda M, K: rotor_family(M, K, C=np.where(M > 1, np.inf, M)),
            r"C \(the damping matrix\) has a non-finite entry",
        ),
        (
            lambda M, K: rotor_family(M, K, C=sp.csr_matrix(np.where(M > 1, np.inf, M))),
            r"C \(the damping matrix\) has a non-finite entry \(inf\) at row 0, column 0",
        ),
        (lambda M, K: rotor_family(np.zeros((0, 0)), K), r"M \(the mass matrix\) must be a non-empty square matrix"),
        (lambda M, K: rotor_family(M, [[1, 2], [3]]), r"K \(the stiffness matrix\) must be a numeric 2-D array"),
    ],
)
def test_bad_matrices_raise_invalid_input_error(build, message):
    _, mats = model("5.9.5")
    with pytest.raises(pf.InvalidInputError, match=message):
        build(mats["M"].toarray(), mats["K"].toarray())


def test_non_symmetric_k_is_accepted_when_not_required():
    rotor, mats = model("coupled")
    with pytest.raises(pf.InvalidInputError, match=r"K \(the stiffness matrix\) is not symmetric"):
        rotor_family(**mats)
    assert_reproduces(rotor_family(**mats, symmetric=("M",)), rotor, speeds=(100.0,))
    assert_reproduces(rotor_family(**mats, symmetric=(), skew_symmetric=()), rotor, speeds=(100.0,))
    assert NAMES == ("M", "K", "C", "G", "Kc")


# ---------------------------------------------------------------------------------------------- ROSS
@pytest.fixture(scope="module")
def rs():
    return pytest.importorskip("ross")


def ross_rotor(rs, bearings):
    """ROSS's rotor_example geometry (six 0.25 m elements of a 50 mm steel shaft, two 280 mm disks at nodes 2
    and 4) on the given bearings at nodes 0 and 6."""
    shaft = [
        rs.ShaftElement(
            0.25,
            idl=0.0,
            odl=0.05,
            material=rs.materials.steel,
            shear_effects=True,
            rotary_inertia=True,
            gyroscopic=True,
        )
        for _ in range(6)
    ]
    disks = [
        rs.DiskElement.from_geometry(n=n, material=rs.materials.steel, width=0.07, i_d=0.05, o_d=0.28) for n in (2, 4)
    ]
    return rs.Rotor(shaft, disks, bearings)


def speed_dependent_bearings(rs):
    """Damped anisotropic bearings whose coefficients ROSS interpolates over a frequency table (a cubic spline)."""
    f = np.linspace(0.0, 500.0, 6)
    return [
        rs.BearingElement(
            n,
            kxx=1e6 * (1 + (f / 500) ** 2),
            kyy=0.8e6 * (1 + f / 500),
            kxy=1e5 * f / 500,
            cxx=400 + 2 * f,
            cyy=300 + f,
            frequency=f,
        )
        for n in (0, 6)
    ]


def test_ross_dof_order_and_matrices(rs):
    from pathfollow.interop.ross import ROSS_DOF, dof_labels, from_ross

    rotor = ross_rotor(rs, speed_dependent_bearings(rs))
    labels = dof_labels(rotor)
    assert (
        labels[:7] == ("x_0", "y_0", "z_0", "alpha_0", "beta_0", "theta_0", "x_1") and len(labels) == rotor.ndof == 42
    )
    assert ROSS_DOF == tuple(label.split("_")[0] for label in labels[:6])
    family = from_ross(rotor)
    assert family.params == ("Omega",) and family.dofs == labels and not family.sparse
    for Omega in (0.0, 123.4, 450.0, 600.0):  # 600: outside the table, extrapolated as ROSS does
        K, C, M = family.matrices(family.resolve({"Omega": Omega}))
        assert np.array_equal(M, rotor.M(Omega)) and np.array_equal(K, rotor.K(Omega))
        assert np.array_equal(C, rotor.C(Omega) + Omega * rotor.G())
        if Omega:  # the bearings make K depend on the speed
            assert not np.array_equal(K, rotor.K(0.0))
    # the Omega derivative by central differences of ROSS's spline: G + dC/dOmega in lam, dK/dOmega
    lam, h = 1.0 + 300j, 1e-3
    d = family.dparam("Omega", lam, {"Omega": 200.0})
    want = (lam * (rotor.C(200 + h) - rotor.C(200 - h)) + rotor.K(200 + h) - rotor.K(200 - h)) / (
        2 * h
    ) + lam * rotor.G()
    assert np.allclose(d, want, rtol=0, atol=1e-6 * np.abs(want).max())
    sparse = from_ross(rotor, sparse=True, dofs=LATERAL)
    assert sparse.sparse and sparse.n == 28 and sparse.dofs[:5] == ("x_0", "y_0", "alpha_0", "beta_0", "x_1")


def ross_campbell(rotor, speeds):
    """ROSS's own Campbell diagram: damped frequencies wd and damping ratios of its six lowest modes (tracked by
    ROSS's MAC criterion), sorted at each speed."""
    camp = rotor.run_campbell(np.asarray(speeds, dtype=float), frequencies=6)
    order = np.argsort(camp.wd, axis=1)
    return np.take_along_axis(camp.wd, order, 1), np.take_along_axis(camp.damping_ratio, order, 1)


def pathfollow_campbell(family, speeds, **options):
    cd = pf.campbell(family, "Omega", (speeds[0], speeds[-1]), p_eval=speeds, n_modes=6, **options)
    assert cd.success and len(cd.branches) == 6
    lam = np.array([[br.eigenvalue[k] for br in cd.branches] for k in range(len(speeds))])
    lam = np.take_along_axis(lam, np.argsort(lam.imag, axis=1), 1)
    return lam.imag, -lam.real / np.abs(lam)


@pytest.mark.parametrize("bearings", ["constant", "speed-dependent"])
def test_campbell_matches_ross_run_campbell(rs, bearings):
    from pathfollow.interop.ross import from_ross

    if bearings == "constant":
        rotor = rs.rotor_example()  # ROSS's own example: 1 MN/m x 0.8 MN/m, undamped
    else:
        rotor = ross_rotor(rs, speed_dependent_bearings(rs))
    speeds = np.array([0.0, 100.0, 250.0, 400.0])
    wd, zeta = ross_campbell(rotor, speeds)
    # the lateral DOFs (the six lowest modes are lateral), by pathfollow's default method for a dense family
    lateral = from_ross(rotor, dofs=LATERAL)
    got_wd, got_zeta = pathfollow_campbell(lateral, speeds)
    assert np.allclose(got_wd, wd, rtol=1e-8, atol=0)
    assert np.allclose(got_zeta, zeta, rtol=0, atol=1e-8)
    if bearings == "constant":
        assert np.allclose(wd[0], [91.79655318, 96.28899977, 274.56594513, 296.50048532, 722.89787495, 765.00042916])
        assert np.all(np.abs(zeta) < 1e-10) and np.all(np.abs(got_zeta) < 1e-10)  # undamped
    else:
        assert np.all(zeta > 1e-3)
    # all six DOFs per node (axial and torsional rigid-body modes included), by the track method
    got_wd, got_zeta = pathfollow_campbell(from_ross(rotor), speeds, method="track")
    assert np.allclose(got_wd, wd, rtol=1e-8, atol=0) and np.allclose(got_zeta, zeta, rtol=0, atol=1e-8)


def test_ross_full_model_spectrum_contains_the_torsional_and_axial_modes(rs):
    from pathfollow.interop.ross import from_ross

    rotor = rs.rotor_example()
    full, lateral = from_ross(rotor), from_ross(rotor, dofs=LATERAL)
    lam_full = family_eigenvalues(full, Omega=300.0)
    lam_lateral = family_eigenvalues(lateral, Omega=300.0)
    # the lateral spectrum is part of the full one; the rest are the axial and torsional modes, which do not
    # depend on the speed, and four eigenvalues at 0 (free axial translation and rotation about the axis)
    rest = family_eigenvalues(from_ross(rotor, dofs=("z", "theta")), Omega=300.0)
    assert_same_spectrum(lam_full, np.concatenate([lam_lateral, rest]), rtol=1e-8)
    assert np.sum(np.abs(rest) < 1e-3) == 4
    assert_same_spectrum(rest, family_eigenvalues(from_ross(rotor, dofs=("z", "theta")), Omega=0.0), rtol=1e-8)
    modal = rotor.run_modal(300.0, sparse=False)  # ROSS's modal analysis, every mode
    positive = np.sort(lam_full.imag[lam_full.imag > 1e-3])
    assert np.allclose(np.sort(modal.evalues.imag[modal.evalues.imag > 0]), positive, rtol=1e-8)


def test_ross_friswell_5_9_1_is_the_fe_rotor(rs):
    # the textbook rotor built in ROSS: its lateral matrices are problems.fe_rotor's, entry by entry, in the same
    # DOF order (x, y, alpha, beta) and signs
    from pathfollow.interop.ross import from_ross

    steel = rs.Material(name="Friswell_steel", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rs.ShaftElement(0.25, idl=0.0, odl=0.05, material=steel) for _ in range(6)]
    disks = [
        rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
        rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35),
    ]
    rotor = rs.Rotor(shaft, disks, [rs.BearingElement(n, kxx=1e6, cxx=0.0) for n in (0, 6)])
    ross_family, ours = from_ross(rotor, dofs=LATERAL), fr.friswell_5_9_1()
    for Omega in (0.0, OMEGA_4000):
        got = ross_family.matrices(ross_family.resolve({"Omega": Omega}))
        want = [A.toarray() for A in ours.matrices(Omega=Omega)][::-1]
        for A, B in zip(got, want):
            assert np.abs(A - B).max() <= 1e-14 * np.abs(B).max()
    assert ross_family.dofs[4:8] == ("x_1", "y_1", "alpha_1", "beta_1")


def test_from_ross_bad_input(rs):
    from pathfollow.interop.ross import from_ross

    rotor = rs.rotor_example()
    with pytest.raises(pf.InvalidInputError, match=r"from_ross needs a ross.Rotor .*got dict"):
        from_ross({})
    with pytest.raises(pf.InvalidInputError, match=r"dofs has unknown kinds \['u'\]"):
        from_ross(rotor, dofs=("x", "u"))
    with pytest.raises(pf.InvalidInputError, match=r"dofs must be a sequence of DOF kinds"):
        from_ross(rotor, dofs="x")
    with pytest.raises(pf.InvalidInputError, match=r"drops DOFs coupled to kept ones: M\[x_0, beta_0\]"):
        from_ross(rotor, dofs=("x", "y"))
    with pytest.raises(pf.InvalidInputError, match=r"sparse must be True or False"):
        from_ross(rotor, sparse="yes")
