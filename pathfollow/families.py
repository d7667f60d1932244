"""Eigenvalue problem families ``L(lam; params) u = 0`` with named real parameters."""

from __future__ import annotations

import inspect
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, Protocol, runtime_checkable

import casadi as ca
import numpy as np
import scipy.sparse as sp

from .casadicall import DenseCall
from .checks import real_number
from .errors import InvalidInputError, PathfollowError

__all__ = ["Family", "Coefficient", "Linear", "PolynomialFamily", "QuadraticFamily", "NonlinearFamily"]

_EPS3 = np.finfo(float).eps ** (1 / 3)
_EPS5 = np.finfo(float).eps ** (1 / 5)


def _diff(f: Callable[[Any], Any], x: complex, scale: float):
    """Fourth-order central difference ``f'(x)`` (step ``eps^(1/5) scale``)."""
    h = _EPS5 * scale
    return (8 * (f(x + h) - f(x - h)) - (f(x + 2 * h) - f(x - 2 * h))) / (12 * h)


@runtime_checkable
class Family(Protocol):
    """What pathfollow asks of a family ``L(lam; params) u = 0``: named real parameters with defaults,
    the matrix and its derivatives at any ``(lam, values)``, and the Krein signature where defined.
    :class:`PolynomialFamily` (and :class:`QuadraticFamily`) and :class:`NonlinearFamily` are the two
    implementations; any object with these members works where a ``Family`` is annotated.

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6, string
    >>> isinstance(rotor6.family(), pf.Family), isinstance(string.family(), pf.Family)
    (True, True)
    """

    params: tuple[str, ...]
    defaults: dict[str, float]
    n: int
    sparse: bool

    def resolve(self, values: Mapping[str, float] | None = None, free: Sequence[str] = ()) -> dict[str, float]: ...

    def matrix(self, lam: complex, values: Mapping[str, float]) -> Any: ...

    def dlam(self, lam: complex, values: Mapping[str, float]) -> Any: ...

    def dlam2(self, lam: complex, values: Mapping[str, float]) -> Any: ...

    def dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> Any: ...

    def dlam_dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> Any: ...

    def evaluate(self, lam: complex, values: Mapping[str, float], param: str) -> tuple[Any, Any, Any]: ...

    def krein(self, lam: complex, u: np.ndarray, values: Mapping[str, float]) -> int | None: ...


class Linear:
    """A coefficient linear in named parameters, ``A_0 + sum_k p_k A_k``, from constant matrices: what
    finite-element models give (``C + Omega G``, ``K + asym K_yy``). Its parameter derivatives are the
    ``A_k`` themselves, exact and free, and a sparse one is evaluated on the matrices' common sparsity
    pattern by one pass over the entries (no sparse arithmetic).

    Parameters
    ----------
    constant : array or scipy.sparse matrix
        ``A_0``.
    terms : mapping
        ``{name: A_k}``, one matrix per parameter.
    defaults : mapping, optional
        Default parameter values (otherwise a parameter must be given).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> J = np.array([[0.0, -1.0], [1.0, 0.0]])
    >>> C = pf.Linear(np.zeros((2, 2)), {"Omega": 2 * J}, defaults={"Omega": 0.0})
    >>> C(Omega=0.5).tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    >>> fam = pf.QuadraticFamily(np.eye(2), C, pf.Linear(np.eye(2), {"kappa": np.diag([0.0, 1.0])}))
    >>> fam.params, fam.coefficients[1].derivative("Omega", {"Omega": 3.0}).tolist()
    (('kappa', 'Omega'), [[0.0, -2.0], [2.0, 0.0]])
    """

    def __init__(self, constant, terms: Mapping[str, Any], defaults: Mapping[str, float] | None = None) -> None:
        if not isinstance(terms, Mapping) or not all(isinstance(k, str) and k.isidentifier() for k in terms):
            raise InvalidInputError(
                f"terms must map parameter names to matrices, e.g. {{'Omega': G}}, got {terms!r:.80}"
            )
        self.constant = _as_matrix(constant, "the constant matrix of Linear")
        self.terms = {k: _as_matrix(A, f"the matrix of {k!r} in Linear") for k, A in terms.items()}
        shapes = {A.shape for A in (self.constant, *self.terms.values())}
        if len(shapes) != 1:
            raise InvalidInputError(f"the matrices of Linear have mismatched shapes {sorted(shapes)}")
        for label, A in (("the constant", self.constant), *self.terms.items()):
            if not np.all(np.isfinite(A.data if sp.issparse(A) else A)):
                raise InvalidInputError(f"the matrix of {label} in Linear contains NaN or inf")
        self.params = tuple(self.terms)
        unknown = set(defaults or {}) - set(self.params)
        if unknown:
            raise InvalidInputError(f"defaults for unknown parameter(s) {sorted(unknown)}; Linear has {self.params}")
        self.defaults = {k: real_number(v, f"the default of {k!r}") for k, v in (defaults or {}).items()}
        mats = [self.constant, *self.terms.values()]
        self.sparse = any(sp.issparse(A) for A in mats)
        if self.sparse:  # all CSR (values and derivatives of one kind), every matrix's entries on the common pattern
            self.constant = sp.csr_matrix(self.constant)
            self.terms = {k: sp.csr_matrix(A) for k, A in self.terms.items()}
            mats = [self.constant, *self.terms.values()]
            pattern = sum((abs(sp.csr_matrix(A)) for A in mats), sp.csr_matrix(self.constant.shape)).tocsr()
            pattern.sort_indices()
            rows, cols = np.repeat(np.arange(pattern.shape[0]), np.diff(pattern.indptr)), pattern.indices
            self._pattern = pattern
            entries = (sp.csr_matrix(A)[rows, cols] for A in mats)  # (a sparse matrix when there are none)
            self._data = [np.asarray(e.toarray() if sp.issparse(e) else e).ravel() for e in entries]

    def __call__(self, **values):
        """The matrix at ``values`` (real numbers; CasADi symbols for a dense one, which traces)."""
        p = [values[k] for k in self.params]
        if not self.sparse:
            return self.constant + sum(x * A for x, A in zip(p, self.terms.values()))
        data = self._data[0] + sum(x * d for x, d in zip(p, self._data[1:]))
        pattern = self._pattern  # (its index arrays copied: the caller owns the matrix)
        A = sp.csr_matrix((data, pattern.indices.copy(), pattern.indptr.copy()), shape=pattern.shape)
        A.eliminate_zeros()  # (the entries of terms switched off: a narrower band)
        return A


class Coefficient:
    """A matrix that is constant or a function of named real parameters.

    The parameter names are the callable's argument names; argument defaults become the
    parameters' defaults. A dense callable written with numpy arithmetic is traced by CasADi
    for exact parameter derivatives; others get complex-step derivatives (exact for callables
    analytic in their arguments, sparse ones included) or, failing that, central differences.
    """

    def __init__(self, value, label: str) -> None:
        self.label = label
        self.fun: Any  # a callable, a Linear or None (a constant)
        if isinstance(value, Linear):
            self.fun, self.params, self.defaults = value, value.params, dict(value.defaults)
        elif callable(value):
            self.fun = value
            try:
                signature = inspect.signature(value)
            except (TypeError, ValueError) as exc:
                raise InvalidInputError(
                    f"{label}: cannot read the parameters of {value!r:.80} ({exc}); pass a function "
                    "whose arguments name the parameters, e.g. lambda Omega, kappa=0: ..."
                ) from exc
            odd = [k for k, v in signature.parameters.items() if v.kind in (v.VAR_POSITIONAL, v.VAR_KEYWORD)]
            if odd:
                raise InvalidInputError(
                    f"{label}: *args / **kwargs ({odd}) cannot name parameters; list each one by name"
                )
            self.params = tuple(signature.parameters)
            self.defaults = {}
            for k, v in signature.parameters.items():
                if v.default is not inspect.Parameter.empty:
                    self.defaults[k] = real_number(v.default, f"the default of {k!r} in {label}")
        else:
            self.fun, self.params, self.defaults = None, (), {}
            self._constant = _as_matrix(value, label)
            data = self._constant.data if sp.issparse(self._constant) else self._constant
            if not np.all(np.isfinite(data)):
                bad = "NaN" if np.any(np.isnan(data)) else "inf"
                raise InvalidInputError(f"the constant matrix {label} contains {bad}; every entry must be finite")
        self._traced: DenseCall | None | Literal[False] = False  # False: not tried yet
        self._cache: dict[tuple, Any] = {}

    def value(self, values: Mapping[str, float]):
        """The matrix at the given parameter values (dense ndarray or sparse CSR; the last few are cached)."""
        if self.fun is None:
            return self._constant
        key = tuple(values[k] for k in self.params)
        if key not in self._cache:
            while len(self._cache) >= 16:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = self._evaluate(values)
        return self._cache[key]

    def _evaluate(self, values: Mapping[str, float]):
        try:
            with np.errstate(all="ignore"):
                A = self.fun(**{k: values[k] for k in self.params})
        except Exception as exc:
            raise InvalidInputError(f"the {self.label} callable raised {exc!r} at {dict(values)}") from exc
        A = _as_matrix(A, self.label)
        data = A.data if sp.issparse(A) else A
        if not np.all(np.isfinite(data)):
            raise InvalidInputError(f"the {self.label} callable returned NaN or inf at {dict(values)}")
        return A

    def derivative(self, name: str, values: Mapping[str, float]):
        """``d(matrix)/d(name)`` at ``values``: exact through CasADi when traceable, else complex step or
        central differences (the last few are cached)."""
        if name not in self.params:
            return None
        if isinstance(self.fun, Linear):
            return self.fun.terms[name]
        at = tuple(values[k] for k in self.params)
        key = (name,) + at
        if key not in self._cache:
            while len(self._cache) >= 16:
                self._cache.pop(next(iter(self._cache)))
            traced = self._trace(values)
            if traced is not None:  # one CasADi call gives the derivatives in every parameter: keep them all
                full = traced(np.array(at))
                for i, k in enumerate(self.params):
                    self._cache[(k,) + at] = full[:, i].reshape(self._shape, order="F")
            else:
                self._cache[key] = self._derivative(name, values)
        return self._cache[key]

    def _derivative(self, name: str, values: Mapping[str, float]):
        """By complex step, or central differences (an untraceable callable)."""
        h = 1e-30 * max(1.0, abs(values[name]))  # complex step: exact for a real matrix analytic in its arguments
        base = self.value(values)
        try:
            if np.iscomplexobj(base.data if sp.issparse(base) else base):
                raise TypeError("complex matrix")
            with np.errstate(all="ignore"):
                stepped = self.fun(**{k: values[k] + (1j * h if k == name else 0) for k in self.params})
            if np.iscomplexobj(stepped.data if sp.issparse(stepped) else np.asarray(stepped)):
                d = stepped.imag / h
                return sp.csr_matrix(d) if sp.issparse(stepped) else np.asarray(d, dtype=float)
        except Exception:  # not analytic in complex arguments: central differences
            pass
        h = _EPS3 * max(1.0, abs(values[name]))
        up, down = dict(values), dict(values)
        up[name] += h
        down[name] -= h
        return (self.value(up) - self.value(down)) / (2 * h)

    def expansion(self, name: str, values: Mapping[str, float], max_degree: int = 4) -> np.ndarray | None:
        """``B`` with ``A(name = q) = sum_k q^k B[k]`` exactly, the other parameters at ``values`` (dense, shape
        ``(degree + 1, n, n)``), or None when ``A`` is not a polynomial of degree at most ``max_degree`` in
        ``name``, or cannot be traced (the structure is decided symbolically, never from samples)."""
        if self.fun is None or name not in self.params:
            A = self.value(values)
            return None if sp.issparse(A) else np.asarray(A)[None]
        if sp.issparse(self.value(values)):
            return None
        q = ca.SX.sym(name)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = _sx(self.fun(**{k: (q if k == name else values[k]) for k in self.params}))
        except Exception:  # not traceable
            return None
        if out is None:
            return None
        terms, derivative = [], ca.vec(out)
        for k in range(max_degree + 2):
            if derivative.nnz() == 0 or not ca.depends_on(derivative, q) and k > 0:
                break
            terms.append(derivative)
            derivative = ca.jacobian(derivative, q)
        else:
            return None
        if derivative.nnz() and ca.depends_on(derivative, q):
            return None
        if derivative.nnz():  # constant k-th derivative
            terms.append(derivative)
        at_zero: Any = ca.Function("taylor", [q], terms)(0.0)  # the casadi stub: one DM (a tuple for several outputs)
        at_zero = at_zero if isinstance(at_zero, (list, tuple)) else [at_zero]
        shape = self.value(values).shape
        factorial = np.cumprod([1.0, *range(1, len(terms))])
        B = np.array([np.asarray(t.full()).reshape(shape, order="F") / f for t, f in zip(at_zero, factorial)])
        # a trace is believed only where it reproduces the callable (numpy casts a symbol written into a float
        # array to nan, say): at the given value and at another
        for q0 in (values[name], values[name] + 1.0):
            try:
                direct = np.asarray(self.value({**values, name: q0}))
            except PathfollowError:
                return None
            series = np.tensordot(q0 ** np.arange(len(B)), B, axes=1)
            if not np.all(np.isfinite(series)) or not np.allclose(
                series, direct, rtol=1e-12, atol=1e-12 * (1 + np.abs(direct).max())
            ):
                return None
        return B

    def symbolic(self, symbols: Mapping[str, ca.SX]) -> ca.SX | None:
        """The matrix as a CasADi expression of the parameter symbols, or None when it cannot be traced
        (sparse, complex or not written with numpy arithmetic)."""
        if self.fun is None:
            A = self._constant
            return None if sp.issparse(A) or np.iscomplexobj(A) else ca.SX(ca.DM(A))
        probe = {k: self.defaults.get(k, 0.0) for k in self.params}
        if self._trace(probe) is None:
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return _sx(self.fun(**{k: symbols[k] for k in self.params}))

    def _trace(self, values: Mapping[str, float]) -> DenseCall | None:
        if self._traced is not False:
            return self._traced
        self._traced = None
        if sp.issparse(self.value(values)):  # a dense symbolic trace of a sparse matrix would cost n^2
            return None
        symbols = ca.SX.sym("p", len(self.params))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = _sx(self.fun(**{k: symbols[i] for i, k in enumerate(self.params)}))
                if out is None:
                    return None
                function = ca.Function("dA", [symbols], [ca.jacobian(ca.vec(out), symbols)])
                reference = self.value(values)
                check = ca.Function("A", [symbols], [out])([values[k] for k in self.params]).full()
                dense = reference.toarray() if sp.issparse(reference) else reference
                if check.shape != dense.shape or not np.allclose(check, dense, rtol=1e-12, atol=1e-12):
                    return None
        except Exception:  # not traceable: finite differences
            return None
        self._shape = dense.shape
        self._traced = DenseCall(function)
        return self._traced


def _sx(out) -> ca.SX | None:
    """A traced callable's output as an SX matrix (None when it is not a real symbolic matrix)."""
    if isinstance(out, np.ndarray):
        if out.dtype != object:
            return None if np.iscomplexobj(out) else ca.SX(ca.DM(out))
        out = ca.vertcat(*[ca.horzcat(*row) for row in np.atleast_2d(out).tolist()])
    return ca.SX(out) if isinstance(out, (ca.SX, ca.DM)) else None


def _as_matrix(A, label: str):
    if sp.issparse(A):
        A = A if isinstance(A, sp.csr_matrix) else sp.csr_matrix(A)
    else:
        try:
            A = np.asarray(A)
        except (TypeError, ValueError) as exc:  # ragged nested lists
            raise InvalidInputError(f"{label} must be a square numeric matrix, got {A!r:.80} ({exc})") from exc
        if A.dtype == object:
            raise InvalidInputError(f"{label} must be a numeric matrix, got an object array")
        A = np.atleast_2d(A)
    if A.dtype.kind not in "biufc":
        raise InvalidInputError(f"{label} must be a numeric matrix, got entries of dtype {A.dtype}")
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise InvalidInputError(f"{label} must be a non-empty square matrix, got shape {A.shape}")
    return A


class PolynomialFamily:
    """``L(lam; p) = sum_j lam^j A_j(p)``.

    Parameters
    ----------
    coefficients : sequence
        ``A_0, A_1, ..., A_k``: arrays (dense or ``scipy.sparse``) or callables of named
        parameters (``lambda Omega, kappa=0: ...``; the argument names are the parameters and
        argument defaults their defaults).
    defaults : mapping, optional
        Default parameter values, overriding those of the signatures.

    Examples
    --------
    The family of :class:`QuadraticFamily`'s example by its coefficients ``A_0, A_1, A_2``:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> J = np.array([[0.0, -1.0], [1.0, 0.0]])
    >>> fam = pf.PolynomialFamily([lambda Omega: (1 - Omega**2) * np.eye(2), lambda Omega: 2 * Omega * J, np.eye(2)])
    >>> fam.params
    ('Omega',)
    >>> cd = pf.campbell(fam, "Omega", (0.0, 2.0), p_eval=np.linspace(0.0, 2.0, 21))
    >>> [round(c.p, 6) for c in cd.crossings if c.eigenvalue.imag >= 0]   # DPs at i and at 0
    [0.0, 1.0]
    """

    def __init__(self, coefficients: Sequence[Any], defaults: Mapping[str, float] | None = None, labels=None) -> None:
        if len(coefficients) < 2:
            raise InvalidInputError("a polynomial family needs at least two coefficient matrices")
        labels = labels or [f"A_{j}" for j in range(len(coefficients))]
        self.coefficients = [Coefficient(A, label) for A, label in zip(coefficients, labels)]
        names: list[str] = []
        self.defaults: dict[str, float] = {}
        for c in self.coefficients:
            names += [k for k in c.params if k not in names]
            self.defaults.update(c.defaults)
        self.params = tuple(names)
        unknown = set(defaults or {}) - set(self.params)
        if unknown:
            raise InvalidInputError(
                f"defaults given for unknown parameter(s) {sorted(unknown)}; parameters are {self.params}"
            )
        self.defaults.update({k: float(v) for k, v in (defaults or {}).items()})
        probe = self.resolve({k: self.defaults.get(k, 0.0) for k in self.params})
        shapes = {c.label: c.value(probe).shape for c in self.coefficients}
        if len(set(shapes.values())) != 1:
            raise InvalidInputError(f"coefficient matrices have mismatched shapes {shapes}")
        self.n = next(iter(shapes.values()))[0]
        self.sparse = any(sp.issparse(c.value(probe)) for c in self.coefficients)
        self.degree = len(self.coefficients) - 1
        self._expansions: dict[tuple, list | None] = {}

    # ----------------------------------------------------------------- parameters
    def resolve(self, values: Mapping[str, float] | None = None, free: Sequence[str] = ()) -> dict[str, float]:
        """All parameter values: ``values``, then defaults; a missing one is an error naming it.

        Values must be finite real numbers: a complex, non-numeric or NaN value is an error naming
        the parameter (before any computation with it).
        """
        try:
            values = dict(values or {})
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"parameter values must be a mapping {{name: value}}, got {values!r:.80}") from exc
        unknown = set(values) - set(self.params)
        if unknown:
            names = sorted(map(str, unknown))
            raise InvalidInputError(f"unknown parameter(s) {names}; this family has {list(self.params)}")
        out = {}
        for k in self.params:
            if k in values:
                out[k] = real_number(values[k], f"the value of parameter {k!r}")
            elif k in self.defaults:
                out[k] = self.defaults[k]
            elif k in free:
                out[k] = 0.0
            else:
                raise InvalidInputError(f"parameter {k!r} has no default: give it in fixed={{{k!r}: value}}")
        return out

    # ----------------------------------------------------------------- matrices
    def matrices(self, values: Mapping[str, float]) -> list:
        return [c.value(values) for c in self.coefficients]

    def matrix(self, lam: complex, values: Mapping[str, float]):
        """``L(lam)`` (complex; sparse CSR when any coefficient is sparse)."""
        return horner([c.value(values) for c in self.coefficients], lam)

    def dlam(self, lam: complex, values: Mapping[str, float]):
        """``dL/dlam``."""
        mats = [c.value(values) for c in self.coefficients]
        return horner([j * A for j, A in enumerate(mats)][1:], lam)

    def dlam2(self, lam: complex, values: Mapping[str, float]):
        """``d^2 L/dlam^2``."""
        mats = [c.value(values) for c in self.coefficients]
        if self.degree < 2:
            return 0 * horner(mats[:1], lam)
        return horner([j * (j - 1) * A for j, A in enumerate(mats)][2:], lam)

    def dlam_dparam(self, name: str, lam: complex, values: Mapping[str, float]):
        """``d^2 L/(dlam d(name))``."""
        present = [(j, c.derivative(name, values)) for j, c in enumerate(self.coefficients) if j > 0]
        present = [(j, d) for j, d in present if d is not None]
        if not present:
            return sp.csr_matrix((self.n, self.n)) if self.sparse else np.zeros((self.n, self.n))
        total = sum(j * lam ** (j - 1) * d for j, d in present)
        return sp.csr_matrix(total) if self.sparse else np.asarray(total)

    def dparam(self, name: str, lam: complex, values: Mapping[str, float]):
        """``dL/d(name)``."""
        derivatives = [(j, c.derivative(name, values)) for j, c in enumerate(self.coefficients)]
        present = [(j, d) for j, d in derivatives if d is not None]
        if not present:
            return sp.csr_matrix((self.n, self.n)) if self.sparse else np.zeros((self.n, self.n))
        total = sum(lam**j * d for j, d in present)
        return sp.csr_matrix(total) if self.sparse else np.asarray(total)

    def expansion(self, name: str, values: Mapping[str, float]) -> list[np.ndarray] | None:
        """Every coefficient as an exact polynomial in ``name`` (see :meth:`Coefficient.expansion`), the
        others at ``values``; None when one is not (or is sparse). Cached per ``(name, values)``."""
        key = (name, tuple(sorted((k, v) for k, v in values.items() if k != name)))
        cache = self._expansions
        if key not in cache:
            if len(cache) >= 8:
                cache.pop(next(iter(cache)))
            terms = [c.expansion(name, values) for c in self.coefficients]
            cache[key] = None if any(t is None for t in terms) else terms
        return cache[key]

    def krein(self, lam: complex, u: np.ndarray, values: Mapping[str, float]) -> int | None:
        """Krein signature; defined for gyroscopic quadratic families only (None here)."""
        return None

    def evaluate(self, lam: complex, values: Mapping[str, float], param: str):
        """``(L, dL/dlam, dL/dparam)`` at ``lam``, each coefficient evaluated once."""
        mats = self.matrices(values)
        L = horner(mats, lam)
        L_lam = horner([j * A for j, A in enumerate(mats)][1:], lam)
        return L, L_lam, self.dparam(param, lam, values)


class QuadraticFamily(PolynomialFamily):
    """``L(lam; p) = lam^2 M(p) + lam C(p) + K(p)``; ``M, C, K`` arrays or callables of named parameters.

    Examples
    --------
    A rotating isotropic shaft in its rotating frame, ``q'' + 2 Omega J q' + (1 - Omega^2) q = 0``
    with a stiffness anisotropy ``kappa``; its eigenvalues at ``kappa = 0`` are ``i (1 +- Omega)``:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> J = np.array([[0.0, -1.0], [1.0, 0.0]])
    >>> fam = pf.QuadraticFamily(np.eye(2), lambda Omega: 2 * Omega * J,
    ...                          lambda Omega, kappa=0.0: (1 - Omega**2) * np.eye(2) + np.diag([0.0, kappa]))
    >>> fam.params, fam.resolve({"Omega": 0.5})
    (('Omega', 'kappa'), {'Omega': 0.5, 'kappa': 0.0})
    >>> bool(abs(np.linalg.det(fam.matrix(1.5j, fam.resolve({"Omega": 0.5})))) < 1e-12)
    True
    """

    def __init__(self, M, C, K, defaults: Mapping[str, float] | None = None) -> None:
        super().__init__([K, C, M], defaults, labels=["K", "C", "M"])
        self._gyroscopic: dict[tuple, bool] = {}

    def is_gyroscopic(self, values: Mapping[str, float], tol: float = 1e-12) -> bool:
        """``M, K`` real symmetric and ``C`` real skew-symmetric at ``values`` (no damping, no circulatory forces;
        the last few answers are kept: a diagram's Krein signs ask once per eigenvalue)."""
        key = (*(float(values[k]) for k in self.params), tol)
        if key not in self._gyroscopic:
            if len(self._gyroscopic) >= 16:
                self._gyroscopic.pop(next(iter(self._gyroscopic)))
            K, C, M = self.matrices(values)
            norm = lambda A: abs(A).max() if sp.issparse(A) else np.max(np.abs(A))
            scale = max(norm(A) for A in (K, C, M)) or 1.0
            real = not any(np.iscomplexobj(A.data if sp.issparse(A) else A) for A in (K, C, M))
            self._gyroscopic[key] = bool(
                real and norm(M - M.T) <= tol * scale and norm(K - K.T) <= tol * scale and norm(C + C.T) <= tol * scale
            )
        return self._gyroscopic[key]

    def krein(self, lam: complex, u: np.ndarray, values: Mapping[str, float]) -> int | None:
        """Krein signature ``sign Im(u^H L_lam(i w) u)`` of an imaginary eigenvalue of a gyroscopic family, else
        None."""
        if abs(lam.real) > 1e-9 * max(1.0, abs(lam)) or not self.is_gyroscopic(values):
            return None
        return int(np.sign(np.vdot(u, self.dlam(lam, values) @ u).imag)) or None


class NonlinearFamily:
    """``T(lam; p) u = 0`` for a matrix function ``T(lam, **params)`` (e.g. a characteristic matrix).

    Parameters
    ----------
    T : callable
        ``T(lam, **params) -> (n, n) complex array``; its keyword arguments name the parameters.
    dT_dlam : callable, optional
        ``dT/dlam`` with the same signature; central differences in the complex plane otherwise.
    defaults : mapping, optional
        Default parameter values (argument defaults of ``T`` are used too).
    guesses : callable, optional
        ``guesses(values, window) -> approximate eigenvalues``, so that :func:`campbell` can
        start without explicit eigenpairs.
    krein : callable, optional
        ``krein(lam, u, values) -> +1, -1 or None``: the model's Krein signature.
    dT_dparam : callable, optional
        ``dT_dparam(name, lam, **params) -> dT/d(name)``; fourth-order central differences otherwise.

    Examples
    --------
    The rotating string (s4)-(s5) of :mod:`problems.string` is one: the exact 2 x 2 characteristic
    matrix, singular at the eigenvalues ``i n (1 +- Omega)`` of the string without eyelet forces:

    >>> import numpy as np
    >>> from problems import string
    >>> fam = string.family()
    >>> type(fam).__name__, fam.params
    ('NonlinearFamily', ('Omega', 'k', 'd', 'mu'))
    >>> lam = string.unperturbed_eigenvalue(1, 1, 0.2)
    >>> lam, bool(abs(np.linalg.det(fam.matrix(lam, fam.resolve({"Omega": 0.2})))) < 1e-12)
    (1.2j, True)
    """

    sparse = False

    def __init__(
        self,
        T: Callable,
        dT_dlam: Callable | None = None,
        defaults: Mapping[str, float] | None = None,
        guesses: Callable | None = None,
        krein: Callable | None = None,
        dT_dparam: Callable | None = None,
    ) -> None:
        signature = inspect.signature(T)
        names = list(signature.parameters)
        self.T, self._dT, self.params = T, dT_dlam, tuple(names[1:])
        self.guesses, self._krein, self._dTp = guesses, krein, dT_dparam
        self.defaults = {
            k: float(v.default)
            for k, v in signature.parameters.items()
            if k in self.params and v.default is not inspect.Parameter.empty
        }
        self.defaults.update({k: float(v) for k, v in (defaults or {}).items()})
        self.n = np.atleast_2d(np.asarray(T(1j, **{k: self.defaults.get(k, 0.0) for k in self.params}))).shape[0]

    resolve = PolynomialFamily.resolve

    def matrix(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        """``T(lam)``."""
        return np.atleast_2d(np.asarray(self.T(lam, **values), dtype=complex))

    def dlam(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        """``dT/dlam`` (from ``dT_dlam``, else fourth-order central differences)."""
        if self._dT is not None:
            return np.atleast_2d(np.asarray(self._dT(lam, **values), dtype=complex))
        return _diff(lambda z: self.matrix(z, values), lam, max(1.0, abs(lam)))

    def evaluate(self, lam: complex, values: Mapping[str, float], param: str):
        """``(T, dT/dlam, dT/dparam)`` at ``lam``."""
        return self.matrix(lam, values), self.dlam(lam, values), self.dparam(param, lam, values)

    def dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        """``dT/d(name)`` (from ``dT_dparam``, else fourth-order central differences)."""
        if self._dTp is not None:
            return np.atleast_2d(np.asarray(self._dTp(name, lam, **values), dtype=complex))
        return _diff(lambda q: self.matrix(lam, {**values, name: q}), values[name], max(1.0, abs(values[name])))

    def dlam2(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        """``d^2 T/dlam^2`` by fourth-order central differences of :meth:`dlam`."""
        return _diff(lambda z: self.dlam(z, values), lam, max(1.0, abs(lam)))

    def dlam_dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        """``d^2 T/(dlam d(name))`` by fourth-order central differences of :meth:`dlam`."""
        return _diff(lambda q: self.dlam(lam, {**values, name: q}), values[name], max(1.0, abs(values[name])))

    def krein(self, lam: complex, u: np.ndarray, values: Mapping[str, float]) -> int | None:
        """The model's Krein signature (None without a ``krein`` hook)."""
        return None if self._krein is None else self._krein(lam, u, values)


def horner(mats: list, lam: complex):
    """``sum_j lam^j mats[j]`` by Horner's rule."""
    total = mats[-1] * (1.0 + 0j)
    for A in reversed(mats[:-1]):
        total = total * lam + A
    return sp.csr_matrix(total) if sp.issparse(total) else np.asarray(total, dtype=complex)
