"""The Hopf and fold demos of ``pathfollow demo --model brusselator|lorenz|catalytic``.

Each continues an equilibrium branch with its stability, prints its Hopf points (frequency, first Lyapunov
coefficient and what its sign means) and folds, tracks the Hopf curve (and the fold curve, if the model has
folds) through them in a second parameter, both ways, and prints their codimension-two points; every number
beside a reference the code does not produce (closed forms for the Brusselator and Lorenz, MatCont's published
values for its catalytic oscillator).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .branch import Branch
from .codim2 import BifurcationCurve, track_fold, track_hopf
from .continuation import continuation

__all__ = ["HopfDemo", "hopf_demos", "run_hopf_demo", "criticality"]


@dataclass(frozen=True)
class HopfDemo:
    """A model ``x' = F(x, p, q)``, its branch in ``p`` at ``q = q0`` and the curves' range in ``q``.

    ``hopf_reference(point) -> (text, {"p": ..., "omega": ..., "l1": ...})`` and ``fold_reference(point) -> (text,
    p)`` give the references printed beside a Hopf point or fold (None: nothing to compare with);
    ``curve_reference = (text, p(q))`` is a closed form of the Hopf curve; ``codim2[kind]`` lists the reference
    codimension-two points ``(p, q, data)``; ``expected`` the numbers of points without which the demo fails."""

    title: str
    F: Callable
    p: str
    q: str
    x0: list
    p0: float
    q0: float
    p_span: tuple[float, float]
    q_span: tuple[float, float]
    branch_settings: dict
    curve_settings: dict
    y: int
    y_label: str
    hopf_reference: Callable | None = None
    fold_reference: Callable | None = None
    curve_reference: tuple[str, Callable] | None = None
    codim2: dict = field(default_factory=dict)
    codim2_source: str = ""
    expected: dict = field(default_factory=dict)


def criticality(l1: float | None) -> str:
    """What the sign of the first Lyapunov coefficient means."""
    if l1 is None or not np.isfinite(l1):
        return "l1 not computed"
    if l1 < 0:
        return "supercritical (a stable cycle is born)"
    if l1 > 0:
        return "subcritical (an unstable cycle is born)"
    return "degenerate (l1 = 0)"


def _brusselator() -> HopfDemo:
    from problems import brusselator

    def hopf_reference(h, A=1.0):
        return (
            "B = 1 + A^2, omega = A, l1 = -(A^2 + 2) / (2 A (2 A^2 + 1))",
            {"p": 1 + A**2, "omega": A, "l1": -(A**2 + 2) / (2 * A * (2 * A**2 + 1))},
        )

    return HopfDemo(
        title="Brusselator u' = A - (B + 1) u + u^2 v, v' = B u - u^2 v: equilibria (A, B/A) in B at A = 1",
        F=lambda x, B, A: brusselator.ode(x, B, A),
        p="B",
        q="A",
        x0=[1.0, 1.0],
        p0=1.0,
        q0=1.0,
        p_span=(1.0, 3.0),
        q_span=(0.2, 3.0),
        branch_settings=dict(ds=0.05),
        curve_settings=dict(ds=0.05, ds_max=0.2),
        y=1,
        y_label="v",
        hopf_reference=hopf_reference,
        curve_reference=("1 + A^2", lambda A: 1 + A**2),
        expected={"hopf": 1},
    )


def _lorenz() -> HopfDemo:
    from problems import lorenz

    def hopf_reference(h):
        r_H, omega = lorenz.hopf()
        return (
            "r_H = sigma (sigma + b + 3) / (sigma - b - 1), omega^2 = 2 sigma b (sigma + 1) / (sigma - b - 1), "
            "l1 of problems/lorenz.py",
            {"p": r_H, "omega": omega, "l1": lorenz.first_lyapunov()},
        )

    return HopfDemo(
        title="Lorenz x' = sigma (y - x), y' = r x - y - x z, z' = x y - b z: the equilibrium C+ in r at "
        "sigma = 10, b = 8/3",
        F=lambda x, r, b: lorenz.rhs(x, r, b),
        p="r",
        q="b",
        x0=list(lorenz.equilibrium(1.5)),
        p0=1.5,
        q0=lorenz.BETA,
        p_span=(1.5, 30.0),
        q_span=(0.2, 6.0),
        branch_settings=dict(ds=0.5, ds_max=1.0),
        curve_settings=dict(ds=0.1, ds_max=0.5),
        y=0,
        y_label="x",
        hopf_reference=hopf_reference,
        curve_reference=("sigma (sigma + b + 3) / (sigma - b - 1)", lambda b: lorenz.hopf(b)[0]),
        expected={"hopf": 1},
    )


def _catalytic() -> HopfDemo:
    from problems import catalytic

    matcont = catalytic.MATCONT_EQUILIBRIA

    def hopf_reference(h):
        label, q2, c1 = min((m for m in matcont if m[0] == "H"), key=lambda m: abs(m[1] - h.p))
        return f"MatCont manual: q2 = {q2:.6f}, Re c1 = omega l1 = {c1:.6f}", {"p": q2, "omega l1": c1}

    def fold_reference(f):
        label, q2, a = min((m for m in matcont if m[0] == "LP"), key=lambda m: abs(m[1] - f.p))
        return f"MatCont manual: q2 = {q2:.6f}", q2

    return HopfDemo(
        title="catalytic oscillator (MatCont's tutorial model): equilibria in q2 at k = 0.4 from the manual's "
        "start q2 = 2.204678",
        F=catalytic.rhs,
        p="q2",
        q="k",
        x0=catalytic.X0,
        p0=catalytic.Q2_0,
        q0=catalytic.K0,
        p_span=(0.5, 2.3),
        q_span=(0.0, 2.0),
        branch_settings=dict(ds=0.01, ds_max=0.025, direction=-1),
        curve_settings=dict(ds=0.005, ds_max=0.01, max_steps=2000),
        y=0,
        y_label="x",
        hopf_reference=hopf_reference,
        fold_reference=fold_reference,
        codim2=catalytic.CODIM2,
        codim2_source="MatCont manual; 40 digits in tests/test_codim2.py",
        expected={"hopf": 2, "fold": 2, "cusp": 1, "bogdanov_takens": 2, "bautin": 2},
    )


_DEMOS: tuple[tuple[str, Callable[[], HopfDemo]], ...] = (
    ("brusselator", _brusselator),
    ("lorenz", _lorenz),
    ("catalytic", _catalytic),
)
"""The demos by model name: each built by its function, which imports its model from ``problems`` (pathfollow
itself does not need them) and holds its references."""


def hopf_demos() -> dict[str, HopfDemo]:
    """The demos by model name (:data:`_DEMOS`)."""
    return {name: build() for name, build in _DEMOS}


def _num(value, fmt: str) -> str:
    return "n/a" if value is None else format(value, fmt)


def _fmt_data(data: dict) -> str:
    return "  ".join(f"{k} = {v:.10g}" for k, v in data.items())


@dataclass
class DemoResult:
    branch: Branch
    curves: dict[str, list[BifurcationCurve]]
    failures: list[str]


def run_hopf_demo(demo: HopfDemo, *, max_steps: int | None, progress) -> DemoResult:
    """Compute and print the demo (stdout); the failures (a branch or curve that did not come out, expected
    points missing) are returned for the exit code."""
    failures: list[str] = []
    branch = _branch(demo, max_steps, progress, failures)
    _print_points(demo, branch, failures)
    curves, found = _curves(demo, branch, max_steps, progress, failures)
    _check_counts(demo, branch, curves, found, failures)
    return DemoResult(branch, curves, failures)


def _branch(demo: HopfDemo, max_steps: int | None, progress, failures: list[str]) -> Branch:
    """The equilibrium branch in ``p`` at ``q0``, its summary printed (how the unstable count changes)."""
    branch_settings = dict(demo.branch_settings)
    if max_steps is not None:
        branch_settings["max_steps"] = max_steps
    G = lambda x, p: demo.F(x, p, demo.q0)
    branch = continuation(G, demo.x0, demo.p0, demo.p_span, stability=True, progress=progress, **branch_settings)
    p = demo.p
    print(demo.title)
    print(f"status: {branch.status} - {branch.message}")
    n_unstable = branch.n_unstable
    assert n_unstable is not None  # stability=True
    changes = [int(n_unstable[0])] + [int(b) for a, b in zip(n_unstable[:-1], n_unstable[1:]) if a != b]
    print(
        f"points: {len(branch)}, {p} in [{branch.p.min():.6g}, {branch.p.max():.6g}]; eigenvalues with Re > 0 along "
        f"the branch (from {p} = {branch.p[0]:.6g}): {' -> '.join(map(str, changes))}"
    )
    if branch.status not in ("stopped", "completed"):
        failures.append(f"the branch ended with status {branch.status!r}: {branch.message}")
    return branch


def _print_points(demo: HopfDemo, branch: Branch, failures: list[str]) -> None:
    """The branch's Hopf points and folds, each beside its reference."""
    p = demo.p
    for h in branch.special_points:
        if h.kind == "hopf":
            omega, l1 = _num(h.frequency, ".12f"), _num(h.lyapunov, ".12g")
            print(
                f"hopf  {p} = {h.p:.12f}  omega = {omega}  l1 = {l1}  {criticality(h.lyapunov)}"
                + ("" if h.status == "located" else f"  ({h.status})")
            )
            if h.frequency is None or h.lyapunov is None:
                failures.append(f"the Hopf point at {p} = {h.p:.10g} has no frequency or l1 ({h.status})")
            elif demo.hopf_reference is not None:
                text, ref = demo.hopf_reference(h)
                computed = {"p": h.p, "omega": h.frequency, "l1": h.lyapunov, "omega l1": h.frequency * h.lyapunov}
                diffs = ", ".join(f"{p if k == 'p' else k} {computed[k] - v:.2e}" for k, v in ref.items())
                print(f"  reference: {text}; differences: {diffs}")
        elif h.kind == "fold":
            print(f"fold  {p} = {h.p:.12f}")
            if demo.fold_reference is not None:
                text, ref = demo.fold_reference(h)
                print(f"  reference: {text}; difference {h.p - ref:.2e}")


def _curves(demo: HopfDemo, branch: Branch, max_steps: int | None, progress, failures: list[str]):
    """The fold and Hopf curves through the branch's first fold and Hopf point, both ways, printed with their
    codimension-two points: ``(curves, found)``, the codimension-two points by kind."""
    p, q = demo.p, demo.q
    curves: dict[str, list[BifurcationCurve]] = {"fold": [], "hopf": []}
    settings = dict(demo.curve_settings, progress=progress)
    if max_steps is not None:
        settings["max_steps"] = max_steps
    starts = [("fold", f) for f in branch.points("fold")[:1]] + [("hopf", h) for h in branch.points("hopf")[:1]]
    found: dict[str, list] = {}
    for kind, start in starts:
        track = track_fold if kind == "fold" else track_hopf
        pieces = [track(demo.F, start, demo.q_span, q0=demo.q0, direction=d, **settings) for d in (1, -1)]
        curves[kind] = pieces
        name = "fold" if kind == "fold" else "Hopf"
        print(f"{name} curve in ({p}, {q}) through {p} = {start.p:.10g} at {q} = {demo.q0:g}, both ways:")
        for piece in pieces:
            print(
                f"  {q} in [{piece.q.min():.6g}, {piece.q.max():.6g}]: {len(piece)} points, status {piece.status} - "
                f"{piece.message}"
            )
            if piece.status not in ("completed", "stopped"):
                failures.append(f"the {name} curve ended with status {piece.status!r}: {piece.message}")
        if kind == "hopf" and demo.curve_reference is not None:
            text, p_of_q = demo.curve_reference
            worst = max(float(np.max(np.abs(piece.p - p_of_q(piece.q)))) for piece in pieces)
            print(f"  closed form {p} = {text}: max |difference| along the curve {worst:.2e}")
        _print_codim2(demo, pieces, found)
    return curves, found


def _print_codim2(demo: HopfDemo, pieces: list[BifurcationCurve], found: dict[str, list]) -> None:
    """The codimension-two points of a curve's pieces, each beside its nearest reference (added to ``found``)."""
    p, q = demo.p, demo.q
    points = sorted((c for piece in pieces for c in piece.special_points), key=lambda c: (c.kind, c.p))
    if not points:
        print("  codimension-two points: none")
    for c in points:
        found.setdefault(c.kind, []).append(c)
        print(f"  {c.kind:<16} {p} = {c.p:.12f}  {q} = {c.q:.12f}  {_fmt_data(c.data)}")
        reference = demo.codim2.get(c.kind, [])
        if reference:
            rp, rq, rdata = min(reference, key=lambda r: abs(r[0] - c.p) + abs(r[1] - c.q))
            print(f"    reference ({demo.codim2_source}): {p} = {rp:.12f}  {q} = {rq:.12f}  {_fmt_data(rdata)}")


def _check_counts(demo: HopfDemo, branch: Branch, curves, found: dict[str, list], failures: list[str]) -> None:
    """A failure for each kind of point found fewer times than ``demo.expected`` says."""
    counts = {"hopf": len(branch.points("hopf")), "fold": len(branch.points("fold"))}
    for kind, pts in found.items():  # a BT point met by both curves counts once
        counts[kind] = len({(round(c.p, 6), round(c.q, 6)) for c in pts})
    tracked = bool(curves["fold"] or curves["hopf"])
    for kind, n in demo.expected.items():
        if kind not in ("hopf", "fold") and not tracked:
            continue  # (no curve to look on: the branch's failure says why)
        if counts.get(kind, 0) < n:
            where = "on the branch" if kind in ("hopf", "fold") else "on the curves"
            failures.append(f"expected {n} {kind} point(s) {where}, found {counts.get(kind, 0)}")


def plot_hopf_demo(demo: HopfDemo, result: DemoResult):
    """The branch (dashed where unstable) and the curves in the ``(p, q)`` plane."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    br = result.branch
    assert br.n_unstable is not None  # run with stability=True
    values = br.x[:, demo.y]
    (line,) = left.plot(br.p, np.where(br.n_unstable == 0, values, np.nan), label="stable")
    left.plot(br.p, np.where(br.n_unstable > 0, values, np.nan), "--", color=line.get_color(), label="unstable")
    for kind, marker in (("hopf", "o"), ("fold", "s")):
        pts = br.points(kind)
        if pts:
            left.plot([h.p for h in pts], [h.x[demo.y] for h in pts], marker, color="k", linestyle="none", label=kind)
    left.legend()
    left.set(xlabel=demo.p, ylabel=demo.y_label, title=f"equilibria at {demo.q} = {demo.q0:g}")
    for kind, color in (("fold", "C0"), ("hopf", "C3")):
        for piece in result.curves[kind]:
            piece.plot(right, color=color)
        if result.curves[kind]:
            right.plot([], [], color=color, label=f"{kind} curve")
    handles, labels = right.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    right.legend(unique.values(), unique.keys())
    right.set(xlabel=demo.p, ylabel=demo.q, title="curves and codimension-two points")
    fig.tight_layout()
    return fig
