"""Constant-matrix rotor models from arrays and files.

The model is ``M q'' + (C + Omega G) q' + (K + Omega K_c) q = 0``: mass ``M``, stiffness ``K``,
damping ``C``, gyroscopic ``G`` (times the spin speed ``Omega``, rad/s) and circulatory ``K_c``
(times ``Omega``, e.g. from internal damping). :func:`rotor_family` turns the matrices into a
:class:`pathfollow.QuadraticFamily` in ``Omega``; :func:`read_rotor_matrices` and :func:`load_rotor`
read them from ``.npz`` archives, MatrixMarket files and MATLAB ``.mat`` files.

Any consistent units will do (SI: kg, N/m, N s/m, kg m^2); ``Omega`` is in the unit of time that
``G`` and ``K_c`` are written per (rad/s for SI matrices), as in :mod:`problems.fe_rotor`.
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io
import scipy.sparse as sp

from ..errors import InvalidInputError
from ..families import Linear, QuadraticFamily

__all__ = ["RotorFamily", "rotor_family", "read_rotor_matrices", "load_rotor", "save_rotor", "NAMES"]

NAMES = ("M", "K", "C", "G", "Kc")
"""The names of the matrices, as keys, variables or file names: mass, stiffness, damping, gyroscopic
and circulatory."""

_ROLE = {"M": "mass", "K": "stiffness", "C": "damping", "G": "gyroscopic", "Kc": "circulatory"}
_MTX = (".mtx", ".mtx.gz", ".mtx.bz2")
_FILE_KINDS = _MTX + (".npy", ".npz")


class RotorFamily(QuadraticFamily):
    """A :class:`~pathfollow.QuadraticFamily` ``lam^2 M + lam (C + Omega G) + (K + Omega K_c)`` that keeps
    its parts: ``parts`` maps ``"M", "K", "C", "G", "Kc"`` to the matrices given (absent ones omitted), and
    ``dofs`` names the degrees of freedom in the order of ``q`` (None when the source gave no names).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> fam = pf.rotor_family(M=np.eye(2), K=np.diag([1.0, 1.2]), dofs=("x", "y"))
    >>> isinstance(fam, pf.QuadraticFamily), fam.dofs
    (True, ('x', 'y'))
    """

    parts: dict
    dofs: tuple | None = None


def _matrix(value, name: str):
    """``value`` as a real 2-D float matrix (CSR if sparse), or InvalidInputError naming ``name``."""
    what = f"{name} (the {_ROLE.get(name, name)} matrix)"
    if callable(value) and not sp.issparse(value):
        raise InvalidInputError(
            f"{what} must be a constant matrix, got the callable {value!r:.60}; for "
            "matrices that depend on parameters build a pathfollow.QuadraticFamily directly"
        )
    if sp.issparse(value):
        A = sp.csr_matrix(value)
    else:
        try:
            A = np.asarray(value)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{what} must be a numeric 2-D array, got {value!r:.60} ({exc})") from exc
        if A.ndim == 0:
            A = A.reshape(1, 1)
    if A.dtype == object or A.dtype.kind not in "biufc" or A.dtype.kind == "b":
        raise InvalidInputError(f"{what} must hold real numbers, got entries of dtype {A.dtype}")
    if A.dtype.kind == "c":
        data = A.data if sp.issparse(A) else A
        if np.any(np.imag(data) != 0):
            raise InvalidInputError(
                f"{what} has complex entries; rotor matrices are real (for complex coefficients "
                "build a pathfollow.QuadraticFamily directly)"
            )
        A = A.real
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise InvalidInputError(f"{what} must be a non-empty square matrix, got shape {A.shape}")
    A = A.astype(float)
    data = A.data if sp.issparse(A) else A
    if not np.all(np.isfinite(data)):
        if sp.issparse(A):
            coo = A.tocoo()
            i = np.flatnonzero(~np.isfinite(coo.data))[0]
            row, col, entry = coo.row[i], coo.col[i], coo.data[i]
        else:
            row, col = np.argwhere(~np.isfinite(A))[0]
            entry = A[row, col]
        raise InvalidInputError(
            f"{what} has a non-finite entry ({entry}) at row {row}, column {col}; every entry must be finite"
        )
    return A


def _asymmetry(A, sign: int) -> tuple[float, float]:
    """``max |A - sign A^T|`` and ``max |A|``."""
    D = A - sign * A.T
    norm = lambda B: float(abs(B).max()) if sp.issparse(B) else float(np.max(np.abs(B)))
    return (norm(D) if (not sp.issparse(D) or D.nnz) else 0.0), (norm(A) if (not sp.issparse(A) or A.nnz) else 0.0)


def rotor_family(
    M,
    K,
    C=None,
    G=None,
    Kc=None,
    *,
    symmetric: Sequence[str] = ("M", "K"),
    skew_symmetric: Sequence[str] = ("G",),
    tol: float = 1e-10,
    scale_damping: bool = False,
    sparse: bool | None = None,
    defaults: Mapping[str, float] | None = None,
    dofs: Sequence[str] | None = None,
) -> RotorFamily:
    """The rotor model ``M q'' + (C + Omega G) q' + (K + Omega Kc) q = 0`` as a family in ``Omega``.

    Parameters
    ----------
    M, K : array or scipy.sparse matrix
        Mass and stiffness (``n x n``, real, finite).
    C, G, Kc : array or scipy.sparse matrix, optional
        Damping, gyroscopic (multiplied by ``Omega``) and circulatory (multiplied by ``Omega``)
        matrices; zero when omitted.
    symmetric, skew_symmetric : names
        The matrices that must be symmetric (default ``M`` and ``K``) and skew-symmetric (default
        ``G``) to ``tol`` relative to their largest entry; a model whose ``K`` holds cross-coupled
        bearing stiffness passes ``symmetric=("M",)``. ``()`` checks nothing.
    scale_damping : bool
        Add the parameter ``damping`` (default 1) multiplying ``C``, as in :mod:`problems.fe_rotor`.
    sparse : bool, optional
        Sparse (CSR) or dense coefficients; by default sparse when any matrix given is sparse
        (a sparse model stays sparse, a dense one dense).
    defaults : mapping, optional
        Default parameter values (``Omega`` defaults to 0).
    dofs : sequence of str, optional
        Names of the degrees of freedom, kept as the family's ``dofs``.

    Returns
    -------
    RotorFamily
        A :class:`~pathfollow.QuadraticFamily` with the parameters ``Omega`` (and ``damping``).

    Examples
    --------
    A Jeffcott rotor on anisotropic bearings with a gyroscopic disk (2 x 2 matrices):

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> fam = pf.rotor_family(M=np.eye(2), K=np.diag([1.0, 1.2]), G=np.array([[0.0, 0.5], [-0.5, 0.0]]))
    >>> fam.params, sorted(fam.parts)
    (('Omega',), ['G', 'K', 'M'])
    >>> pf.rotor_family(M=np.eye(2), K=np.array([[1.0, 0.3], [0.0, 1.0]]))
    Traceback (most recent call last):
        ...
    pathfollow.errors.InvalidInputError: K (the stiffness matrix) is not symmetric: ...
    """
    given = {"M": M, "K": K, "C": C, "G": G, "Kc": Kc}
    parts = {name: _matrix(A, name) for name, A in given.items() if A is not None}
    _check_parts(parts, symmetric, skew_symmetric, tol)
    n = parts["M"].shape[0]
    if sparse is None:
        sparse = any(sp.issparse(A) for A in parts.values())
    convert = (lambda A: sp.csr_matrix(A)) if sparse else (lambda A: A.toarray() if sp.issparse(A) else np.array(A))
    mats = {name: convert(A) for name, A in parts.items()}
    zero = sp.csr_matrix((n, n)) if sparse else np.zeros((n, n))
    damping_matrix, stiffness_matrix = _in_omega(mats, zero, scale_damping)
    family = RotorFamily(mats["M"], damping_matrix, stiffness_matrix, defaults=defaults)
    family.parts = parts
    if dofs is not None:
        dofs = tuple(dofs)
        if len(dofs) != n or not all(isinstance(d, str) for d in dofs):
            raise InvalidInputError(f"dofs must name each of the {n} degrees of freedom (strings), got {len(dofs)}")
        family.dofs = dofs
    return family


def _check_parts(parts: dict, symmetric: Sequence[str], skew_symmetric: Sequence[str], tol: float) -> None:
    """The matrices all have the shape of ``M``, and those named in ``symmetric`` / ``skew_symmetric`` are so to
    ``tol`` relative to their largest entry; else an error that says what to check."""
    n = parts["M"].shape[0]
    wrong = {name: A.shape for name, A in parts.items() if A.shape != (n, n)}
    if wrong:
        shapes = ", ".join(f"{name} {A.shape}" for name, A in parts.items())
        raise InvalidInputError(f"the matrices must all have the shape of M {(n, n)}; got {shapes}")
    for label, names in (("symmetric", symmetric), ("skew_symmetric", skew_symmetric)):
        if isinstance(names, str) or not all(isinstance(k, str) for k in names):
            raise InvalidInputError(f"{label} must be a sequence of matrix names such as ('M', 'K'), got {names!r:.60}")
        unknown = [k for k in names if k not in NAMES]
        if unknown:
            raise InvalidInputError(f"{label} names unknown matrices {unknown}; the matrices are {list(NAMES)}")
    if not (isinstance(tol, (int, float, np.floating)) and np.isfinite(tol) and tol >= 0):
        raise InvalidInputError(f"tol must be a finite number >= 0, got {tol!r:.60}")
    for names, sign, word in ((symmetric, 1, "symmetric"), (skew_symmetric, -1, "skew-symmetric")):
        for name in names:
            if name in parts:
                defect, size = _asymmetry(parts[name], sign)
                if defect > tol * size:
                    fix = f"leave {name!r} out of {'symmetric' if sign == 1 else 'skew_symmetric'}=..."
                    raise InvalidInputError(
                        f"{name} (the {_ROLE[name]} matrix) is not {word}: max |{name} {'-' if sign == 1 else '+'} "
                        f"{name}^T| = {defect:.3g} is {defect / size:.3g} of its largest entry (tol = {tol:g}); "
                        f"check the DOF order and units, or {fix} if that is the model"
                    )


def _in_omega(mats: dict, zero, scale_damping: bool) -> tuple[Any, Any]:
    """The damping and stiffness coefficients of the quadratic family: linear in ``Omega`` (and ``damping``)
    where those enter, else constant matrices."""
    C0, Gm, K0, Kcm = mats.get("C", zero), mats.get("G"), mats["K"], mats.get("Kc")
    terms = {}
    if Gm is not None or Kcm is None or scale_damping:  # (Omega in no matrix: still a family in it, flat lines)
        terms["Omega"] = zero if Gm is None else Gm
    if scale_damping:
        terms["damping"] = C0
    defaults = {"Omega": 0.0, "damping": 1.0}
    damping_matrix = Linear(zero if scale_damping else C0, terms, {k: defaults[k] for k in terms}) if terms else C0
    stiffness_matrix = K0 if Kcm is None else Linear(K0, {"Omega": Kcm}, {"Omega": 0.0})
    return damping_matrix, stiffness_matrix


# ---------------------------------------------------------------------------------------------- files
def _kind(path: Path) -> str | None:
    name = path.name.lower()
    for suffix in _MTX + (".npy", ".npz", ".mat"):
        if name.endswith(suffix):
            return suffix
    return None


def _stem(path: Path, kind: str) -> str:
    return path.name[: len(path.name) - len(kind)]


def _read_one(path: Path, label: str):
    """One matrix from a MatrixMarket, ``.npy`` or single-matrix ``.npz`` file."""
    kind = _kind(path)
    try:
        if kind in _MTX:
            A = scipy.io.mmread(str(path))
            return sp.csr_matrix(A) if sp.issparse(A) else np.asarray(A)
        if kind == ".npy":
            return np.load(path, allow_pickle=False)
        if kind == ".npz":
            with np.load(path, allow_pickle=False) as archive:
                names = list(archive.files)
            if {"format", "shape", "data"} <= set(names):
                return sp.load_npz(path)
            if len(names) == 1:
                with np.load(path, allow_pickle=False) as archive:
                    return archive[names[0]]
            raise InvalidInputError(
                f"{label}: {path} holds {names}, not one matrix; save one matrix per file "
                "(numpy.save, scipy.sparse.save_npz, scipy.io.mmwrite)"
            )
    except InvalidInputError:
        raise
    except Exception as exc:
        raise InvalidInputError(f"{label}: cannot read {path} as a {kind} file ({exc})") from exc
    raise InvalidInputError(f"{label}: {path} is not a matrix file this reader knows; use one of {list(_FILE_KINDS)}")


def _read_archive(path: Path, kind: str) -> dict[str, Any]:
    """The variables of an ``.npz`` archive or a MATLAB ``.mat`` file."""
    if kind == ".npz":
        try:
            with np.load(path, allow_pickle=False) as archive:
                if {"format", "shape", "data"} <= set(archive.files):
                    raise InvalidInputError(
                        f"{path} is a single scipy.sparse matrix (scipy.sparse.save_npz), not a rotor model; put "
                        "M.npz, K.npz, ... in one directory and load the directory, or pass a mapping "
                        "{'M': 'M.npz', 'K': 'K.npz', ...}"
                    )
                return {k: archive[k] for k in archive.files}
        except InvalidInputError:
            raise
        except ValueError as exc:  # object arrays need pickle
            raise InvalidInputError(
                f"cannot read {path} without unpickling ({exc}); save numeric arrays with "
                "numpy.savez(path, M=M, K=K, ...)"
            ) from exc
        except (OSError, zipfile.BadZipFile) as exc:
            raise InvalidInputError(f"cannot read {path} as a .npz archive ({exc})") from exc
    try:
        content = scipy.io.loadmat(str(path), simplify_cells=True)
    except NotImplementedError as exc:  # MATLAB v7.3 (HDF5)
        raise InvalidInputError(
            f"{path} is a MATLAB v7.3 (HDF5) file, which scipy.io.loadmat does not read; save it "
            "from MATLAB with save(file, 'M', 'K', ..., '-v7')"
        ) from exc
    except Exception as exc:
        raise InvalidInputError(f"cannot read {path} as a MATLAB .mat file ({exc})") from exc
    content = {k: v for k, v in content.items() if not k.startswith("__")}
    structs = [k for k, v in content.items() if isinstance(v, dict)]
    if len(content) == 1 and structs:  # one struct holding the matrices as fields
        content = dict(content[structs[0]])
    return content


def _match(available: Mapping[str, Any], keys: Mapping[str, str], where: str, extra: str) -> dict[str, Any]:
    """Pick the matrices out of ``available`` (a variable or file name each): exact name first, else the one
    name equal ignoring case."""
    chosen: dict[str, Any] = {}
    used: set[str] = set()
    for name in NAMES:
        wanted = keys.get(name, name)
        if wanted in available:
            hit: str | None = wanted
        else:
            folded = [k for k in available if k.lower() == wanted.lower()]
            if len(folded) > 1:
                raise InvalidInputError(
                    f"{where} has {folded}, which differ only in case; map one of them: "
                    f"keys={{{name!r}: {folded[0]!r}}}"
                )
            hit = folded[0] if folded else None
            if hit is None and name in keys:
                raise InvalidInputError(
                    f"keys maps {name!r} to {wanted!r}, but {where} has no {wanted!r}; it has {sorted(available)}"
                )
        if hit is not None:
            chosen[name], used = available[hit], used | {hit}
    missing = [name for name in ("M", "K") if name not in chosen]
    if missing:
        raise InvalidInputError(
            f"{where} has no {' and no '.join(missing)} ({', '.join(_ROLE[m] for m in missing)}); "
            f"it has {sorted(available)}: name them {list(NAMES)}, or map them, e.g. "
            f"keys={{{missing[0]!r}: {sorted(available)[0] if available else 'name'!r}}}"
        )
    unknown = sorted(set(available) - used)
    if unknown and extra == "error":
        raise InvalidInputError(
            f"{where} has {unknown}, which is not one of the matrices {list(NAMES)}; if it is one "
            f"of them, map it (keys={{'C': {unknown[0]!r}}} reads C from {unknown[0]!r}), else "
            "pass extra='ignore'"
        )
    return chosen


def read_rotor_matrices(source, *, keys: Mapping[str, str] | None = None, extra: str = "error") -> dict[str, Any]:
    """The matrices of a rotor model from files, by name ``"M", "K", "C", "G", "Kc"``.

    Parameters
    ----------
    source : path or mapping
        * an ``.npz`` archive (``numpy.savez(path, M=M, K=K, ...)``; dense arrays);
        * a MATLAB ``.mat`` file (``scipy.io.loadmat``: MATLAB's sparse matrices arrive as
          ``scipy.sparse``; v4 to v7, not v7.3), with the matrices as variables or as the fields of
          its one struct;
        * a directory of one file per matrix, named after it: ``M.mtx``, ``K.mtx``, ... (MatrixMarket,
          also ``.mtx.gz``), ``.npy`` (``numpy.save``) or ``.npz`` (``scipy.sparse.save_npz``); other
          files are not looked at;
        * a mapping ``{"M": path, "K": path, ...}`` of such files.
    keys : mapping, optional
        The name in the file of a matrix whose name there differs, e.g. ``{"M": "Mass", "K": "Kxx"}``
        (names are otherwise matched exactly, else ignoring case).
    extra : {"error", "ignore"}
        What to do with variables or files that are none of the matrices.

    Returns
    -------
    dict
        ``{"M": ..., "K": ..., ...}`` holding the matrices found (``M`` and ``K`` always), as read:
        numpy arrays or ``scipy.sparse`` matrices.
    """
    keys = dict(keys or {})
    bad = [k for k in keys if k not in NAMES]
    if bad:
        raise InvalidInputError(f"keys maps unknown matrices {bad}; the matrices are {list(NAMES)}")
    if not all(isinstance(v, str) for v in keys.values()):
        raise InvalidInputError(f"keys must map matrix names to names in the file (strings), got {keys!r:.80}")
    if extra not in ("error", "ignore"):
        raise InvalidInputError(f"extra must be 'error' or 'ignore', got {extra!r:.40}")
    if isinstance(source, Mapping):
        if keys:
            raise InvalidInputError(
                "keys renames variables inside a file; with a mapping of files, key the mapping "
                f"by the matrix names {list(NAMES)} instead"
            )
        unknown = [k for k in source if k not in NAMES]
        if unknown:
            raise InvalidInputError(f"the mapping has keys {unknown}, which are not matrix names; use {list(NAMES)}")
        missing = [k for k in ("M", "K") if k not in source]
        if missing:
            raise InvalidInputError(f"the mapping has no {' and no '.join(missing)}; give at least M and K")
        out = {}
        for name, path in source.items():
            if not isinstance(path, (str, os.PathLike)):
                raise InvalidInputError(
                    f"the mapping's {name!r} must be a file path, got {path!r:.60}; pass arrays "
                    "to rotor_family(M=..., K=...) instead"
                )
            path = Path(path)
            if not path.is_file():
                raise InvalidInputError(f"{name}: no file {path}")
            if _kind(path) not in _FILE_KINDS:
                raise InvalidInputError(
                    f"{name}: {path} is not a matrix file this reader knows; use one of {list(_FILE_KINDS)}"
                )
            out[name] = _read_one(path, name)
        return out
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidInputError(
            f"source must be a path (a .npz, a .mat, a directory of .mtx files) or a mapping "
            f"{{'M': path, ...}}, got {source!r:.60}"
        )
    path = Path(source)
    if not path.exists():
        raise InvalidInputError(f"no file or directory {path}")
    if path.is_dir():
        files: dict[str, Path] = {}
        for child in sorted(path.iterdir()):
            kind = _kind(child)
            if child.is_file() and kind in _FILE_KINDS:
                stem = _stem(child, kind)
                if stem in files:
                    raise InvalidInputError(
                        f"{path} has two files for {stem!r}: {files[stem].name} and {child.name}; keep one"
                    )
                files[stem] = child
        if not files:
            raise InvalidInputError(
                f"the directory {path} has no matrix files ({', '.join(_FILE_KINDS)}); it should hold M.mtx, K.mtx, ..."
            )
        chosen = _match(files, keys, f"the directory {path}", extra)
        return {name: _read_one(file, name) for name, file in chosen.items()}
    kind = _kind(path)
    if kind not in (".npz", ".mat"):
        raise InvalidInputError(
            f"{path}: a rotor model is read from a .npz archive, a .mat file, a directory of "
            "matrix files or a mapping {'M': path, ...}; for one MatrixMarket file per matrix "
            "pass their directory or a mapping"
        )
    return _match(_read_archive(path, kind), keys, str(path), extra)


def load_rotor(source, *, keys: Mapping[str, str] | None = None, extra: str = "error", **options) -> RotorFamily:
    """:func:`rotor_family` of the matrices :func:`read_rotor_matrices` reads from ``source``; ``options``
    (``symmetric``, ``skew_symmetric``, ``tol``, ``scale_damping``, ``sparse``, ``defaults``, ``dofs``) go
    to :func:`rotor_family`.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from pathfollow.interop import save_rotor
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_rotor(f"{folder}/jeffcott.npz", M=np.eye(2), K=np.diag([1.0, 1.2]))
    ...     fam = pf.load_rotor(path)
    >>> fam.params, fam.parts["K"].tolist()
    (('Omega',), [[1.0, 0.0], [0.0, 1.2]])
    """
    unknown = sorted(
        set(options) - {"symmetric", "skew_symmetric", "tol", "scale_damping", "sparse", "defaults", "dofs"}
    )
    if unknown:
        raise InvalidInputError(
            f"load_rotor got unknown options {unknown}; it takes keys, extra and the options of "
            "rotor_family (symmetric, skew_symmetric, tol, scale_damping, sparse, defaults, dofs)"
        )
    return rotor_family(**read_rotor_matrices(source, keys=keys, extra=extra), **options)


def save_rotor(target, M, K, C=None, G=None, Kc=None) -> Path:
    """Write the matrices where :func:`load_rotor` reads them: ``target`` ending in ``.npz`` (dense arrays) or
    ``.mat`` (MATLAB v5; sparse ones stay sparse), else a directory (created) of MatrixMarket files
    ``M.mtx``, ``K.mtx``, ... (sparse ones in coordinate format, dense ones as arrays). Returns the path."""
    parts = {
        name: _matrix(A, name) for name, A in (("M", M), ("K", K), ("C", C), ("G", G), ("Kc", Kc)) if A is not None
    }
    path = Path(target)
    kind = _kind(path)
    if kind == ".npz":
        np.savez(path, **{k: (A.toarray() if sp.issparse(A) else A) for k, A in parts.items()})
    elif kind == ".mat":
        scipy.io.savemat(str(path), {k: (sp.csc_matrix(A) if sp.issparse(A) else A) for k, A in parts.items()})
    elif kind is None:
        path.mkdir(parents=True, exist_ok=True)
        for k, A in parts.items():
            scipy.io.mmwrite(str(path / f"{k}.mtx"), A, precision=17)
    else:
        raise InvalidInputError(f"save_rotor writes a .npz, a .mat or a directory of .mtx files, got {path}")
    return path
