"""method="track" (pathfollow.tracking) against independent references: closed forms, fine dense sweeps, direct
solves."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from references import fine_tracks

import pathfollow as pf
from pathfollow.band import Band
from pathfollow.eigenbranch import degenerate_slopes
from problems import rotor6, string


def _track_changes(cd, reference, fine, p_eval):
    """(branch, p) where a branch moves to another reference track between two of its values."""
    idx = np.searchsorted(fine, p_eval)
    changes = []
    for i, br in enumerate(cd.branches):
        track = [int(np.argmin(np.abs(reference[k] - br.eigenvalue[j]))) for j, k in enumerate(idx)]
        changes += [(i, p_eval[j]) for j in range(1, len(track)) if track[j] != track[j - 1]]
    return changes


def _worst_residual(cd, fam, fixed):
    base = fam.resolve(fixed, free=("Omega",))
    worst = 0.0
    for br in cd.branches:
        for p, lam, u in zip(br.p, br.eigenvalue, br.eigenvector):
            L = fam.matrix(lam, {**base, "Omega": p})
            L = L.toarray() if sp.issparse(L) else L
            worst = max(worst, np.linalg.norm(L @ u) / np.linalg.norm(L))
    return worst


def test_string_fd_branches_keep_identity_against_a_fine_sweep():
    fam, fixed = string.fd_family(40), {"d": 0.1, "k": 0.5}
    fine = np.linspace(0.0, 0.5, 2001)
    reference = fine_tracks(fam, fixed, fine, keep=24, shift=5j)
    p_eval = fine[::40]
    # the default max_angle, and with the margin the module documents
    wider = pf.campbell(
        fam, "Omega", (0.0, 0.5), fixed=fixed, p_eval=p_eval, k=8, shift=5j, method="track", max_angle=0.3
    )
    assert _track_changes(wider, reference, fine, p_eval) == []
    cd = pf.campbell(fam, "Omega", (0.0, 0.5), fixed=fixed, p_eval=p_eval, k=8, shift=5j, method="track")
    assert len(cd.branches) == 8 and all(
        br.status == "completed" and np.array_equal(br.p, p_eval) for br in cd.branches
    )
    assert _track_changes(cd, reference, fine, p_eval) == []
    for j, k in enumerate(np.searchsorted(fine, p_eval)):  # each value one of the reference eigenvalues
        ours = np.array([br.eigenvalue[j] for br in cd.branches])
        assert np.max(np.min(np.abs(ours[:, None] - reference[k][None, :]), axis=1)) <= 1e-9
    assert _worst_residual(cd, fam, fixed) <= 1e-10


def test_rotor_passes_the_real_eps_by_the_arclength_convention():
    fam, fixed = rotor6.family(), rotor6.FIG1
    fine = np.linspace(0.0, 3.0, 3001)
    reference = fine_tracks(fam, fixed, fine)
    p_eval = fine[::20]
    cd = pf.campbell(fam, "Omega", (0.0, 3.0), fixed=fixed, p_eval=p_eval, method="track")
    assert all(br.status == "completed" for br in cd.branches)
    eps = sorted({round(ep.p, 6) for br in cd.branches for ep in br.exceptional_points})
    assert len(eps) == 6 and 0.9 <= eps[0] and eps[-1] <= 2.1  # the six real EPs of the Fig. 1 rotor
    for i, p in _track_changes(cd, reference, fine, p_eval):  # identity changes only across a recorded EP
        assert any(p - 0.02 - 1e-9 <= ep.p <= p + 1e-9 for ep in cd.branches[i].exceptional_points)
    assert _worst_residual(cd, fam, fixed) <= 1e-10
    # the same convention as the arclength method, which decides every EP interval
    slow = pf.campbell(fam, "Omega", (0.0, 3.0), fixed=fixed, p_eval=p_eval[:40])
    for a, b in zip(cd.branches, slow.branches):
        assert np.max(np.abs(a.eigenvalue[:40] - b.eigenvalue)) <= 1e-8


def test_unperturbed_rotor_from_its_doublets_follows_i5():
    p_eval = np.linspace(0.0, 8.0, 81)
    cd = pf.campbell(rotor6.family(), "Omega", (0.0, 8.0), p_eval=p_eval, method="track")
    assert cd.success, cd.message
    lines = rotor6.unperturbed_branches()
    matched = []
    for br in cd.branches:
        errors = [np.max(np.abs(br.eigenvalue - line.eigenvalue(br.p))) for line in lines]
        assert min(errors) <= 1e-10
        matched.append(int(np.argmin(errors)))
    assert sorted(matched) == list(range(12))


def test_unperturbed_fd_string_from_its_doublets_follows_the_discrete_dispersion():
    # modes e^{i n phi} of the periodic mesh: lam^2 + 2 i Omega s_n lam + (1 - Omega^2) c_n = 0, with
    # s_n = sin(n h) / h and c_n = 4 sin^2(n h / 2) / h^2 (D1, D2 applied to the mode): an exact reference
    N = 40
    h = 2 * np.pi / N
    # the doublet's slopes at Omega = 0, from sparse null spaces: -+ i s_n, and the waves e^{+-i n phi}
    fam = string.fd_family(N)
    n = 3
    s_n, c_n = np.sin(n * h) / h, 4 * np.sin(n * h / 2) ** 2 / h**2
    pairs = degenerate_slopes(fam, "Omega", fam.resolve({"Omega": 0.0}), 1j * np.sqrt(c_n))
    assert np.allclose(sorted(slope.imag for _, slope in pairs), [-s_n, s_n], rtol=0, atol=1e-9)
    wave = np.exp(1j * n * h * np.arange(N))
    for u, slope in pairs:
        mode = wave if slope.imag < 0 else wave.conj()
        assert abs(np.vdot(mode, u)) >= (1 - 1e-9) * np.linalg.norm(mode) * np.linalg.norm(u)
    p_eval = np.linspace(0.0, 0.5, 41)
    cd = pf.campbell(string.fd_family(N), "Omega", (0.0, 0.5), p_eval=p_eval, k=8, shift=2.5j, method="track")
    lines = []
    for n in range(-N // 2 + 1, N // 2):
        s_n, c_n = np.sin(n * h) / h, 4 * np.sin(n * h / 2) ** 2 / h**2
        root = np.sqrt(p_eval**2 * s_n**2 + (1 - p_eval**2) * c_n)
        lines += [1j * (-p_eval * s_n + root), 1j * (-p_eval * s_n - root)]
    matched = []
    for br in cd.branches:
        assert br.status == "completed"
        errors = [np.max(np.abs(br.eigenvalue - line)) for line in lines]
        assert min(errors) <= 1e-10  # on one line all the way, through the crossings on the path
        matched.append(int(np.argmin(errors)))
        # the starting eigenvector is the one the branch continues from (the doublet's smooth basis)
        u0, u1 = br.eigenvector[0], br.eigenvector[1]
        assert abs(np.vdot(u0, u1)) >= 0.99 * np.linalg.norm(u0) * np.linalg.norm(u1)
    assert len(set(matched)) == len(cd.branches) == 8


def test_a_doublet_the_parameter_does_not_split_is_tracked_as_one():
    # K = (1 + p) K0 on the periodic mesh: every doublet stays one, lam = +-i sqrt((1 + p) c_n); its
    # slopes are equal, so each branch keeps the start vector it was given in the eigenspace
    N = 24
    h = 2 * np.pi / N
    K0 = sp.diags([-np.ones(N - 1), 2 * np.ones(N), -np.ones(N - 1)], [-1, 0, 1], format="lil") / h**2
    K0[0, N - 1] = K0[N - 1, 0] = -1 / h**2
    K0 = sp.csr_matrix(K0)
    fam = pf.QuadraticFamily(sp.identity(N, format="csr"), sp.csr_matrix((N, N)), lambda Omega=0.0: (1 + Omega) * K0)
    p_eval = np.linspace(0.0, 0.5, 11)
    cd = pf.campbell(fam, "Omega", (0.0, 0.5), p_eval=p_eval, k=4, shift=2.5j, method="track")
    c = 4 * np.sin(np.arange(1, 4) * h / 2) ** 2 / h**2
    lines = [1j * np.sqrt((1 + p_eval) * c_n) for c_n in c]
    assert len(cd.branches) == 4
    for br in cd.branches:
        assert br.status == "completed"
        assert min(np.max(np.abs(br.eigenvalue - line)) for line in lines) <= 1e-10
    # the two branches of a doublet keep spanning its eigenspace (neither collapses onto the other)
    pairs = [
        (a, b)
        for i, a in enumerate(cd.branches)
        for b in cd.branches[i + 1 :]
        if abs(a.eigenvalue[0] - b.eigenvalue[0]) < 1e-6
    ]
    assert len(pairs) == 2
    for a, b in pairs:
        unit = lambda U: U / np.linalg.norm(U, axis=1)[:, None]
        assert np.max(np.abs(np.einsum("ij,ij->i", unit(a.eigenvector).conj(), unit(b.eigenvector)))) <= 0.9


def test_band_lu_solves_like_a_general_sparse_lu():
    rng = np.random.default_rng(7)
    n = 300
    periodic = sp.diags(
        [rng.standard_normal(n - 1), 4 + rng.standard_normal(n), rng.standard_normal(n - 1)], [-1, 0, 1], format="lil"
    )
    periodic[0, n - 1], periodic[n - 1, 0] = 1.0, -1.0
    shuffle = rng.permutation(n)
    mats = [sp.csr_matrix(periodic)[shuffle][:, shuffle], sp.identity(n, format="csr")]
    band = Band([mats])
    assert band.narrow and max(band.kl, band.ku) <= 4
    sigma = 0.3 + 2.0j
    solve = band.factor(band.entries(mats), sigma ** np.arange(2), n).solve
    b = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    expected = spla.spsolve((mats[0] + sigma * mats[1]).tocsc().astype(complex), b)
    assert np.allclose(solve(b), expected, rtol=1e-12, atol=1e-12)
    # a pattern outside the band is refused (the tracker then uses a general sparse LU there)
    wider = sp.csr_matrix(([1.0], ([0], [n // 2])), shape=(n, n))
    assert band.entries([mats[0] + wider, mats[1]]) is None
    # an explicit zero is structure: the band holds it, for the values where the entry is filled
    stored = sp.csr_matrix(mats[0] + wider)
    stored[0, n // 2] = 0.0
    assert stored.nnz == mats[0].nnz + 1 and abs(stored - mats[0]).max() == 0
    with_zero = Band([[stored, mats[1]]])
    filled = [mats[0] + wider, mats[1]]
    solve = with_zero.factor(with_zero.entries(filled), sigma ** np.arange(2), n).solve
    expected = spla.spsolve((filled[0] + sigma * filled[1]).tocsc().astype(complex), b)
    assert np.allclose(solve(b), expected, rtol=1e-12, atol=1e-12)
    # a two-dimensional mesh has no narrow band
    second = sp.diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(60, 60))
    lap = sp.kronsum(second, second)
    assert not Band([[lap.tocsr()]]).narrow


def test_track_refuses_what_it_cannot_do():
    fam = rotor6.family()
    with pytest.raises(pf.InvalidInputError, match="p_eval"):
        pf.campbell(fam, "Omega", (0.0, 1.0), method="track")
    with pytest.raises(pf.InvalidInputError, match="outside the span"):
        pf.campbell(fam, "Omega", (0.0, 1.0), p_eval=[0.0, 0.5, 1.5], method="track")
    with pytest.raises(pf.InvalidInputError, match="polynomial family"):
        pf.campbell(string.family(), "Omega", (0.0, 0.2), p_eval=[0.0, 0.1, 0.2], method="track")


def test_a_wide_band_keeps_its_shifts_and_its_eigenvalues(monkeypatch):
    # a 5,000-DOF rotor: a band LU costs several corrector rounds, so a shift serves until a value needs more than
    # two solves; the eigenvalues are those of fresh shifts at every value (to the tracker's tolerance), and of
    # shift-invert ARPACK at the last speed (an independent solver)
    from problems import fe_rotor

    fam = fe_rotor.scale_rotor(1249).family()
    speeds = np.linspace(0.0, 1200.0, 21)
    made = []
    factor = Band.factor
    monkeypatch.setattr(Band, "factor", lambda self, *args: made.append(1) or factor(self, *args))
    options = dict(fixed={"asym": 0.7}, p_eval=speeds, n_modes=6, progress=False)
    kept = pf.campbell(fam, "Omega", (0.0, 1200.0), **options)
    n_kept, made[:] = len(made), []
    fresh = pf.campbell(fam, "Omega", (0.0, 1200.0), renew_after=0, **options)
    assert kept.status == fresh.status == "completed"
    assert n_kept <= 0.6 * len(made)  # (72 of 133 here; 129 of 899 at 20,000 DOF and 100 speeds)
    for a, b in zip(kept.branches, fresh.branches):
        assert np.max(np.abs(a.eigenvalue - b.eigenvalue) / np.abs(b.eigenvalue)) <= 1e-7
    K, C, M = fam.matrices(fam.resolve({"asym": 0.7, "Omega": 1200.0}))
    n = fam.n
    A = sp.bmat([[None, sp.identity(n)], [-K, -C]], format="csc").astype(complex)
    B = sp.bmat([[sp.identity(n), None], [None, M]], format="csc")
    for br in kept.branches:
        (lam,) = spla.eigs(A, k=1, M=B, sigma=br.eigenvalue[-1], return_eigenvectors=False, v0=np.ones(2 * n))
        assert abs(lam - br.eigenvalue[-1]) <= 1e-7 * abs(lam)


def _assembled_as_scipy(pattern, data, mats, band):
    """The stack, row norms and band entries gathered on ``pattern`` are scipy's vstack, the dense row sums and
    ``Band.entries`` of ``mats``."""
    dense = [A.toarray() if sp.issparse(A) else np.asarray(A) for A in mats]
    assert np.array_equal(pattern.stack(data).toarray(), np.vstack(dense).astype(complex))
    assert np.allclose(pattern.norms(data), [np.abs(D).sum(axis=1).max() for D in dense], rtol=1e-15, atol=0)
    entries, reference = pattern.entries(data), band.entries([sp.csr_matrix(D) for D in dense])
    if reference is None:
        assert entries is None
        return
    (slots, compact), (expected_slots, expected) = entries, reference
    got = np.zeros((len(mats), dense[0].shape[0] * band.rows), dtype=complex)
    want = np.zeros_like(got)
    got[:, slots], want[:, expected_slots] = compact, expected
    assert np.array_equal(got, want)


def test_the_coefficient_layout_kept_between_values_is_scipys_assembly():
    # the tracker's stack, row norms and band entries of a new value are gathers on the pattern kept from the last
    # one: against scipy's vstack, dense row sums and Band.entries, for a pattern kept, one that changes (an entry
    # switched off; one moved within its row), non-canonical input (duplicates that cancel, unsorted indices),
    # empty rows, other formats and complex data
    from pathfollow.tracking import _Layout

    rng = np.random.default_rng(3)
    n = 40
    base = sp.diags([rng.standard_normal(n - 1), 3 + rng.standard_normal(n), rng.standard_normal(n - 1)], [-1, 0, 1])
    base = sp.csr_matrix(base)
    messy = sp.csr_matrix(
        (np.r_[base.data, 5.0, -5.0], np.r_[base.indices, n - 2, n - 2], np.r_[base.indptr[:-1], base.nnz + 2]),
        shape=(n, n),
    )  # (two extra entries in the last row, duplicates of its first that cancel)
    messy.indices[messy.indptr[3] : messy.indptr[4]] = messy.indices[messy.indptr[3] : messy.indptr[4]][::-1].copy()
    messy.data[messy.indptr[3] : messy.indptr[4]] = messy.data[messy.indptr[3] : messy.indptr[4]][::-1].copy()
    assert not messy.has_canonical_format
    switched_off = base.copy()
    switched_off.data[0] = 0.0
    switched_off.eliminate_zeros()
    moved = base.copy()  # the same indptr, one index moved: row 5's entry at column 4 goes to column 7
    moved.indices[moved.indptr[5]] = 7
    moved.sort_indices()
    tail_empty = sp.csr_matrix(sp.diags(np.r_[np.ones(n - 1), 0.0]))
    tail_empty.eliminate_zeros()  # (the last row empty: its norm is a row of the stack with no entries)
    identity = sp.identity(n, format="csr")
    cases = [
        [base, 2.0 * base, identity],
        [1.5 * base, -base, identity],  # the pattern kept
        [moved, base, identity],  # it changes: an index moved (the same indptr)
        [switched_off, base, identity],  # an entry switched off
        [base, moved, tail_empty],
        [messy, (1 + 2j) * base, identity],  # non-canonical, complex
        [messy.tocoo(), base.toarray(), np.eye(n)],  # other formats
        [base + sp.csr_matrix(([1.0], ([0], [n - 1])), shape=(n, n)), base, np.eye(n)],  # outside the band
    ]
    band = Band([cases[0], [moved, base, identity]])
    layout = _Layout(band)
    for mats in cases:
        canonical, pattern, data = layout.gather(mats)
        assert all(A.has_canonical_format for A in canonical)
        _assembled_as_scipy(pattern, data, mats, band)
    assert messy.nnz == base.nnz + 2  # the caller's matrix is left as it was


def test_a_value_keeps_its_own_pattern_when_the_next_has_another():
    # a value's norms and band entries are gathered on first use: after a value on another pattern (Omega = 0, where
    # the gyroscopic entries of a Linear coefficient vanish) they are still its own
    from pathfollow.tracking import _At, _Layout

    n = 30
    K = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr")
    G = sp.diags([np.ones(n - 1), -np.ones(n - 1)], [-1, 1], format="csr")
    fam = pf.QuadraticFamily(sp.identity(n, format="csr"), pf.Linear(0.01 * sp.identity(n), {"Omega": G}), K)
    band = Band([fam.matrices({"Omega": 0.5})])
    layout = _Layout(band)
    first = _At(fam, {"Omega": 0.5}, layout)
    second = _At(fam, {"Omega": 0.0}, layout)
    assert second._pattern is not first._pattern  # (the damping alone at Omega = 0: a narrower pattern)
    for at, p in ((first, 0.5), (second, 0.0)):
        _assembled_as_scipy(at._pattern, at._data, fam.matrices({"Omega": p}), band)
        dense = [A.toarray() for A in fam.matrices({"Omega": p})]
        assert np.allclose(at.norms, [np.abs(D).sum(axis=1).max() for D in dense], rtol=1e-15, atol=0)
        solve, sigma = at.shift(0.3 + 1.1j), 0.3 + 1.1j
        b = np.cos(np.arange(n)) + 0j
        x = solve(b)
        assert np.linalg.norm(sum(sigma**j * D for j, D in enumerate(dense)) @ x - b) <= 1e-12 * np.linalg.norm(b)


def test_one_blas_thread_nests_and_restores(monkeypatch):
    # one BLAS thread while a context is open; the limit is set once however deep the nesting (a limit per context
    # would cost more than the small evaluations inside), and restored when the last one closes
    import threading

    from threadpoolctl import ThreadpoolController, threadpool_info

    from pathfollow.tracking import one_blas_thread

    blas = lambda: [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]
    before = blas()
    if not before:
        pytest.skip("threadpoolctl sees no BLAS library here")
    made, restored, in_force = [], [], []  # the limits set and restored, and how many were in force as each was set

    def limit(self, **kw):
        in_force.append(len(made) - len(restored))
        made.append(kw)  # (before it is set: another thread's limit while this one is being set overlaps it)
        limiter = original(self, **kw)
        restore = limiter.restore_original_limits
        limiter.restore_original_limits = lambda: restored.append(1) or restore()
        return limiter

    original = ThreadpoolController.limit
    monkeypatch.setattr(ThreadpoolController, "limit", limit)

    @one_blas_thread()
    def inside(depth):
        assert set(blas()) == {1}
        return inside(depth - 1) if depth else blas()

    with one_blas_thread():
        assert inside(3) == [1] * len(before)
        with pytest.raises(RuntimeError), one_blas_thread():
            raise RuntimeError("a failure inside")
        assert set(blas()) == {1}
    assert blas() == before and len(made) == len(restored) == 1

    # threads opening and closing theirs in any order: never two limits in force at once (the second would save the
    # first's one thread as the original, and restore that), each one restored. (What a BLAS reports in between is
    # its own: some builds keep a limit set in a thread to that thread.)
    def worker(start, k):
        start.wait()
        for m in range(50):
            with one_blas_thread():
                if (m + k) % 5 == 0:
                    threading.Event().wait(1e-5)

    for _ in range(10):
        start = threading.Barrier(2)
        threads = [threading.Thread(target=worker, args=(start, k)) for k in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    assert len(made) == len(restored) > 1 and set(in_force) == {0}
