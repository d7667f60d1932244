"""A narrow band of a sparse matrix pattern and LAPACK's band LU on it: for the one-dimensional meshes of strings,
beams and rotor shafts (numbered along the shaft, or reordered by reverse Cuthill-McKee) ``gbtrf`` factors
``L(sigma)`` several times faster than a general sparse LU (at 20,000 DOF 4 ms against 23 ms, a solve 1 ms
against 4 ms)."""

from __future__ import annotations

import numpy as np
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

__all__ = ["Band", "BandLU"]


class Band:
    """A narrow band of a sparse family's pattern, where there is one (in the given order, or else reordered by
    reverse Cuthill-McKee): then ``L(sigma)`` is factorised by LAPACK's band LU (``gbtrf``), far cheaper than a
    general sparse LU for the one-dimensional meshes of strings, beams and rotors."""

    def __init__(self, samples, max_width: int = 32) -> None:
        # stored entries, explicit zeros included: a coefficient may fill them at other parameter values
        structure = [sp.csr_matrix(A) for mats in samples for A in mats]
        ones = [sp.csr_matrix((np.ones(A.nnz), A.indices.copy(), A.indptr.copy()), shape=A.shape) for A in structure]
        self.pattern = pattern = sum(ones).tocsr()  # (ones on every stored entry: a sample for a wider band)
        coo = pattern.tocoo()
        perm = reverse_cuthill_mckee(pattern + pattern.T, symmetric_mode=True)
        inv = np.argsort(perm)
        offset = inv[coo.row] - inv[coo.col]
        # None: the given order, when it is as narrow (an FE mesh numbered along the shaft): solves without gathers
        given = np.abs(coo.row - coo.col).max(initial=0) <= np.abs(offset).max(initial=0)
        self.perm: np.ndarray | None = None if given else perm
        self.inv: np.ndarray | None = None if given else inv
        offset = offset if self.perm is not None else coo.row - coo.col
        self.kl, self.ku = max(int(offset.max()), 0), max(int(-offset.min()), 0)
        self.rows = 2 * self.kl + self.ku + 1  # LAPACK band storage, with room for the fill of pivoting
        self.narrow = max(self.kl, self.ku) <= max_width
        self._layout: tuple | None = None  # the last patterns seen, and where their entries go

    def entries(self, mats) -> tuple[np.ndarray, np.ndarray] | None:
        """``(slots, compact)``: the band slots the coefficients fill (flat indices into LAPACK band storage,
        transposed: a row per column) and their values there, a row per coefficient; None if an entry falls
        outside the band.
        Only the slots some coefficient fills are stored: about half the band, which for a narrow band of
        many columns makes evaluating and combining the coefficients twice as cheap."""
        mats = [sp.csr_matrix(A) for A in mats]
        for A in mats:
            A.sum_duplicates()
        patterns = [(A.indptr, A.indices) for A in mats]
        if self._layout is None or not all(
            np.array_equal(a, c) and np.array_equal(b, d) for (a, b), (c, d) in zip(patterns, self._layout[0])
        ):
            layout = self.layout(mats)
            if layout is None:
                return None
            self._layout = (patterns, *layout)
        _, slots, index = self._layout
        compact = np.zeros((len(mats), len(slots)), dtype=complex)
        for k, (A, at) in enumerate(zip(mats, index)):
            compact[k, at] = A.data  # the positions of one coefficient are distinct
        return slots, compact

    def layout(self, mats) -> tuple[np.ndarray, list[np.ndarray]] | None:
        """``(slots, index)`` of :meth:`entries` for canonical CSR ``mats``: the slots, and for each coefficient
        where its entries go among them; None if an entry falls outside the band."""
        where = []
        for A in mats:
            i, j = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr)), A.indices
            if self.inv is not None:
                i, j = self.inv[i], self.inv[j]
            if np.any(i - j > self.kl) or np.any(j - i > self.ku):
                return None
            where.append(j * self.rows + (self.kl + self.ku + i - j))
        slots = np.unique(np.concatenate(where))
        return slots, [np.searchsorted(slots, w) for w in where]

    def factor(self, entries: tuple[np.ndarray, np.ndarray], powers: np.ndarray, n: int) -> BandLU:
        """The LU of ``sum_k powers[k] A_k`` from the coefficients on their band slots (``entries``)."""
        slots, compact = entries
        values = powers[0] * compact[0]
        for p, row in zip(powers[1:], compact[1:]):  # (numpy's powers @ compact takes 14 times longer)
            values += p * row
        ab = np.zeros((n, self.rows), dtype=complex)
        ab.reshape(-1)[slots] = values
        return BandLU(self, *lapack.zgbtrf(ab.T, self.kl, self.ku, overwrite_ab=True)[:3])


class BandLU:
    """A band LU (:meth:`Band.factor`): ``solve(b)`` (``b`` a vector or columns; ``transpose`` for ``A^T``),
    ``singular`` when a pivot vanished, and ``logabsdet = log |det A|``."""

    def __init__(self, band: Band, lu: np.ndarray, ipiv: np.ndarray, info: int) -> None:
        self.lu, self.ipiv, self.kl, self.ku = lu, ipiv, band.kl, band.ku
        self.perm, self.inv = band.perm, band.inv
        self.singular = info != 0
        with np.errstate(divide="ignore"):
            self.logabsdet = -np.inf if self.singular else float(np.sum(np.log(np.abs(lu[band.kl + band.ku]))))

    def solve(self, b: np.ndarray, transpose: bool = False) -> np.ndarray:
        if self.singular:
            return np.full(b.shape, np.nan, dtype=complex)
        perm, inv, trans = self.perm, self.inv, 1 if transpose else 0
        if perm is None:
            return lapack.zgbtrs(self.lu, self.kl, self.ku, b, self.ipiv, trans=trans)[0]
        return lapack.zgbtrs(self.lu, self.kl, self.ku, b[perm], self.ipiv, trans=trans)[0][inv]
