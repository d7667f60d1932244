"""The ``pathfollow`` command."""

from __future__ import annotations

import argparse
import json
import math
import sys
import traceback
import warnings
from pathlib import Path

import numpy as np

from .branch import Branch
from .continuation import Event, continuation
from .errors import InvalidInputError, PathfollowError, PathfollowWarning

__all__ = ["main"]


def _table(branch: Branch) -> str:
    rows = [f"{'kind':<14}{'p':>22}{'max|x|':>14}{'index':>7}  status"]
    for q in branch.special_points:
        rows.append(f"{q.kind:<14}{q.p:>22.15g}{np.max(np.abs(q.x)):>14.6g}{q.index:>7}  {q.status}")
    return "\n".join(rows)


def _progress(args: argparse.Namespace) -> bool | None:
    """No bar with ``--quiet``; otherwise a bar when stderr is a terminal."""
    return False if args.quiet else None


def _output_file(path: str, option: str) -> None:
    """An output file must go into an existing directory (checked before any work)."""
    target = Path(path)
    if target.is_dir():
        raise _UsageError(f"{option} {path!r} is a directory; give a file name")
    parent = target.parent
    if not parent.is_dir():
        raise _UsageError(
            f"{option} {path!r}: the directory {str(parent)!r} does not exist; create it first or write elsewhere"
        )


def _failed(command: str, failures: list[str]) -> int:
    """Name every failed result on stderr; exit code 1 if there is one, else 0."""
    if not failures:
        return 0
    print(f"pathfollow {command}: {len(failures)} result(s) failed:", file=sys.stderr)
    for line in failures:
        print(f"  - {line}", file=sys.stderr)
    return 1


_BRATU_DEFAULTS = {"n": 200, "u_max": 6.0, "max_steps": 500, "ds_max": 0.5}


def demo(args: argparse.Namespace) -> int:
    """``--model bratu`` (the default): the Bratu demo; otherwise a Hopf/fold demo (:mod:`pathfollow.demos`)."""
    if args.output:
        if Path(args.output).suffix.lower() != ".png":
            raise _UsageError(f"-o must end in .png, got {args.output!r}")
        _output_file(args.output, "-o")
    if args.model == "bratu":
        for key, value in _BRATU_DEFAULTS.items():
            if getattr(args, key) is None:
                setattr(args, key, value)
        return _bratu_demo(args)
    return _hopf_demo(args)


def _hopf_demo(args: argparse.Namespace) -> int:
    """An equilibrium branch with its stability, Hopf points (omega, l1) and folds, the Hopf and fold curves in a
    second parameter and their codimension-two points, each beside its reference."""
    from .demos import hopf_demos, plot_hopf_demo, run_hopf_demo

    for key in ("n", "u_max", "ds_max"):
        if getattr(args, key) is not None:
            raise _UsageError(f"--{key.replace('_', '-')} applies to the Bratu demo only (--model bratu)")
    if args.max_steps is not None and args.max_steps < 1:
        raise _UsageError(f"--max-steps must be at least 1, got {args.max_steps}")
    if args.save:
        if Path(args.save).suffix not in (".npz", ".json"):
            raise _UsageError(f"--save must end in .npz or .json, got {args.save!r}")
        _output_file(args.save, "--save")
    spec = hopf_demos()[args.model]
    with warnings.catch_warnings():  # a failed branch or curve is reported below, with the exit code
        warnings.simplefilter("ignore", PathfollowWarning)
        result = run_hopf_demo(spec, max_steps=args.max_steps, progress=_progress(args))
    if args.save:
        result.branch.save(args.save)
        print(f"branch written to {args.save}")
    if args.output:
        import matplotlib.pyplot as plt

        fig = plot_hopf_demo(spec, result)
        fig.savefig(args.output, dpi=150)
        plt.close(fig)
        print(f"figure written to {args.output}")
    return _failed("demo", result.failures)


def _bratu_demo(args: argparse.Namespace) -> int:
    """Continue the 1-D Bratu problem through its fold up to ``max u = u_max`` and print a summary."""
    from problems.bratu import FOLD_1D, bratu

    if not args.ds_max > 0:
        raise _UsageError(f"--ds-max must be positive, got {args.ds_max:g}")
    if args.max_steps < 1:
        raise _UsageError(f"--max-steps must be at least 1, got {args.max_steps}")
    if args.save:
        if Path(args.save).suffix not in (".npz", ".json"):
            raise _UsageError(f"--save must end in .npz or .json, got {args.save!r}")
        _output_file(args.save, "--save")
    problem = bratu(args.n)
    u_max = Event(lambda u, p: np.max(u) - args.u_max, name=f"max u = {args.u_max:g}", terminal=True)
    with warnings.catch_warnings():  # a failed branch is reported below, with the exit code
        warnings.simplefilter("ignore", PathfollowWarning)
        branch = continuation(
            problem.F,
            problem.x0,
            0.0,
            (0.0, 4.0),
            jac=problem.jac,
            events=[u_max],
            ds=min(0.1, args.ds_max),
            ds_max=args.ds_max,
            max_steps=args.max_steps,
            progress=_progress(args),
        )
    print(f"Bratu u'' + p exp(u) = 0 on (0, 1), {args.n} interior nodes (h = 1/{args.n + 1})")
    print(f"status: {branch.status} - {branch.message}")
    print(f"points: {len(branch)}, arclength {branch.s[-1]:.6g}, p in [{branch.p.min():.6g}, {branch.p.max():.6g}]")
    stats = branch.stats
    print(
        f"jacobian: {stats['jacobian']}, factorisations: {stats['factorizations']}, "
        f"rejected steps: {stats['rejected_steps']}, max residual {branch.residual.max():.2e}"
    )
    print("special points:")
    print(_table(branch))
    for q in branch.points("fold"):
        print(f"fold vs continuous p* = {FOLD_1D}: difference {q.p - FOLD_1D:.3e} (O(h^2))")
    if args.save:
        branch.save(args.save)
        print(f"branch written to {args.save}")
    if args.output:
        import matplotlib

        matplotlib.use("Agg")
        ax = branch.plot(y=lambda u: np.max(u))
        ax.set(xlabel="p", ylabel="max u", title=f"Bratu, {args.n} interior nodes")
        ax.figure.savefig(args.output, dpi=150)
        matplotlib.pyplot.close(ax.figure)
        print(f"figure written to {args.output}")
    failures = []
    if branch.status not in ("stopped", "completed"):
        failures.append(f"the Bratu branch ended with status {branch.status!r}: {branch.message}")
    if not branch.points("fold"):
        failures.append(
            "no fold was found on the branch (it should lie near p = 3.51); raise --max-steps or lower --ds-max"
        )
    return _failed("demo", failures)


def _model(name: str, settings: list[str], plane_free: bool):
    """``(model spec, family, values)`` for a model name and ``--set NAME=VALUE`` items; with
    ``plane_free`` the values start from the model's default perturbation (exit 2 on bad items)."""
    from problems.paper import MODELS

    if name not in MODELS:
        raise _UsageError(f"unknown model {name!r}; choose one of {', '.join(MODELS)}")
    spec = MODELS[name]
    family = spec["family"]()
    fixed = dict(spec["fixed"]) if plane_free else {}
    for item in settings:
        key, sep, value = item.partition("=")
        if not sep:
            raise _UsageError(f"--set takes NAME=VALUE, got {item!r}")
        if key not in family.params:
            raise _UsageError(f"unknown parameter {key!r} for {name}; its parameters are {', '.join(family.params)}")
        if plane_free and key in spec["plane"]:
            raise _UsageError(f"{key!r} spans the plane {spec['plane']}; set only the other parameters")
        try:
            fixed[key] = float(value)
        except ValueError:
            raise _UsageError(f"--set {key}= needs a number, got {value!r}") from None
    return spec, family, fixed


class _UsageError(Exception):
    """Bad command-line input: reported in one line, exit code 2."""


def _range(text: str, what: str, strict: bool = True) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(":"))
    except ValueError:
        raise _UsageError(f"{what} takes A:B (two numbers), got {text!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise _UsageError(f"{what} {text}: both ends must be finite numbers")
    if b < a or (strict and a == b):
        raise _UsageError(f"{what} {text}: need A < B (an increasing range), e.g. {what} {min(a, b):g}:{max(a, b):g}")
    return a, b


def _window(spec, args) -> dict:
    window = dict(spec["window"])
    if args.window:
        window[spec["plane"][0]] = _range(args.window, "--window")
    if args.frequency:
        window["frequency"] = _range(args.frequency, "--frequency", strict=False)
    return window


def campbell_command(args: argparse.Namespace) -> int:
    """A Campbell diagram of a model (parameters not set take their defaults: the unperturbed model):
    PNG (the diagram over the decay rates) or CSV/NPZ (exact)."""
    from .campbell import campbell

    spec, family, fixed = _model(args.model, args.set, plane_free=False)
    param = args.param or spec["plane"][0]
    if param not in family.params:
        raise _UsageError(
            f"unknown parameter {param!r} for {args.model}; its parameters are {', '.join(family.params)}"
        )
    if param in fixed:
        raise _UsageError(
            f"--set {param}={fixed[param]:g} sets the swept parameter {param!r}; choose its range with --span A:B "
            "(or sweep another one with --param)"
        )
    if args.points < 2:
        raise _UsageError(f"--points must be at least 2 (the values of {param} in the output), got {args.points}")
    span = _range(args.span, "--span") if args.span else spec["window"][spec["plane"][0]]
    suffix = Path(args.out).suffix.lower()
    if suffix not in (".png", ".csv", ".npz"):
        raise _UsageError(f"--out must end in .png, .csv or .npz, got {args.out!r}")
    _output_file(args.out, "--out")
    cd = campbell(
        family, param, span, fixed, p_eval=np.linspace(span[0], span[1], args.points), progress=_progress(args)
    )
    if suffix == ".png":
        cd.plot().savefig(args.out, dpi=150)
    else:
        cd.save(args.out)
    print(f"{len(cd.branches)} branches over {param} in [{span[0]:g}, {span[1]:g}] with {fixed}: {args.out}")
    for c in cd.crossings:
        if c.kind == "crossing":
            print(
                f"  DP  {param} = {c.p:.10f}  lambda = {c.eigenvalue:.10f}  branches {c.branches}  {c.signature or ''}"
            )
    for e in cd.stability_events:
        print(f"  {e.kind:<10}{param} = {e.p:.10f}  lambda = {e.eigenvalue:.10f}  branch {e.branch}")
    return _failed(
        "campbell",
        [f"{br.label} ended with status {br.status!r}: {br.message}" for br in cd.branches if br.status != "completed"],
    )


_TEXTBOOK = {f"friswell-5.9.{k}": f"friswell_5_9_{k}" for k in range(1, 6)}


def _rotor_model(name: str, elements: int | None):
    """``(family, lateral DOF pairs or None)``: a textbook rotor of :mod:`problems.fe_rotor`, or the matrices in a
    file (:func:`pathfollow.load_rotor`: .npz, .mat, .mtx)."""
    if name in _TEXTBOOK:
        from problems import fe_rotor

        rotor = getattr(fe_rotor, _TEXTBOOK[name])(elements or 6)
        return rotor.family(), rotor.lateral_pairs
    if elements is not None:
        raise _UsageError("--elements sets the mesh of a textbook rotor; a model from a file has its own")
    if not Path(name).exists():
        raise _UsageError(f"{name!r} is neither a textbook rotor ({', '.join(_TEXTBOOK)}) nor an existing file")
    from .interop import load_rotor

    return load_rotor(name), None


def rotor_command(args: argparse.Namespace) -> int:
    """An engineer's Campbell diagram of an FE rotor: the lowest modes over a speed range in the chosen units,
    whirl-coded (textbook rotors), with the excitation lines and critical speeds; PNG, CSV or NPZ."""
    from .campbell import campbell
    from .plots import plot_rotor_campbell
    from .units import from_rad_per_s, to_rad_per_s

    if args.modes < 1 or args.points < 2:
        raise _UsageError(f"--modes must be at least 1 and --points at least 2, got {args.modes} and {args.points}")
    try:
        harmonics = tuple(float(h) for h in args.harmonics.split(","))
    except ValueError:
        raise _UsageError(f"--harmonics takes numbers separated by commas, e.g. 1,2; got {args.harmonics!r}") from None
    suffix = Path(args.out).suffix.lower()
    if suffix not in (".png", ".csv", ".npz"):
        raise _UsageError(f"--out must end in .png, .csv or .npz, got {args.out!r}")
    _output_file(args.out, "--out")
    family, pairs = _rotor_model(args.model, args.elements)
    a, b = _range(args.span, "--span", strict=True)
    speeds = to_rad_per_s(np.linspace(a, b, args.points), args.speed_unit)
    cd = campbell(family, "Omega", (speeds[0], speeds[-1]), p_eval=speeds, n_modes=args.modes, progress=_progress(args))
    if suffix == ".png":
        plot_rotor_campbell(
            cd, speed=args.speed_unit, frequency=args.frequency_unit, whirl=pairs, harmonics=harmonics
        ).savefig(args.out, dpi=150)
    else:
        cd.save(args.out)
    f, s = args.frequency_unit, args.speed_unit
    print(f"{len(cd.branches)} modes of {args.model} over {a:g}-{b:g} {s}: {args.out}")
    for i, br in enumerate(cd.branches):
        whirl = f"  {br.whirl(pairs)[-1]:<8}" if pairs is not None else ""
        print(
            f"  mode {i}: {from_rad_per_s(br.frequency[0], f):.6g} -> {from_rad_per_s(br.frequency[-1], f):.6g} {f}"
            f"{whirl}  log dec {br.log_decrement[-1]:.4g}"
        )
    for c in cd.critical_speeds(harmonics):
        print(f"  critical speed {c.harmonic:g}x: {from_rad_per_s(c.p, s):.6g} {s} (mode {c.branch})")
    return _failed(
        "rotor",
        [f"{br.label} ended with status {br.status!r}: {br.message}" for br in cd.branches if br.status != "completed"],
    )


def _ep_failures(found, plane) -> list[str]:
    """The results of a search that did not come out: EPs not converged, DPs whose predicted EPs were not found
    (flagged EPs, converged but with no parent DP in the window, are listed as a warning, not a failure)."""
    where = lambda ep: ", ".join(f"{k} = {ep.params[k]:.8g}" for k in plane)
    out = [f"EP at {where(ep)} has status {ep.status!r}: {ep.message}" for ep in found if ep.status != "converged"]
    out += [
        f"DP at {where(dp)}, lambda = {dp.eigenvalue:.8g}: {dp.status}: {dp.message}"
        for dp in found.diabolical_points
        if dp.status not in ("ok", "no_ep_predicted")
    ]
    for ep in found.flagged:
        print(
            f"pathfollow: warning: EP at {where(ep)} is flagged (no parent DP in the window): {ep.message}",
            file=sys.stderr,
        )
    return out


def _graph_failures(g, prefix: str = "") -> list[str]:
    """The failed results stored in a singularity graph: EPs not converged, DPs whose EPs were not found, cuts and
    curves that failed (flagged EPs, converged but with no parent DP in the window, are a warning)."""
    out = []
    for node, a in g.nodes(data=True):
        if a.get("kind") == "EP" and a.get("status", "converged") != "converged":
            out.append(f"{prefix}{node} has status {a.get('status')!r}")
        if a.get("kind") == "DP" and a.get("status", "ok") not in ("ok", "no_ep_predicted"):
            out.append(f"{prefix}{node} is {a['status']}: {a.get('note', '')}")
        if a.get("kind") == "EP" and a.get("flagged"):
            print(f"pathfollow: warning: {prefix}{node} is flagged (no parent DP in the window)", file=sys.stderr)
    for u, v, key, a in g.edges(keys=True, data=True):
        if "status" in a and a["status"] not in ("completed", "dp", "closed"):
            out.append(
                f"{prefix}{a.get('kind', key)} {u} -> {v} ended with status {a['status']!r}: {a.get('message', '')}"
            )
    return out


def eps_command(args: argparse.Namespace) -> int:
    """The EPs of a model in its plane, each with its parent DP (table, or JSON with --json)."""
    from .epsearch import find_eps

    spec, family, fixed = _model(args.model, args.set, plane_free=True)
    found = find_eps(family, spec["plane"], fixed, _window(spec, args), progress=_progress(args))
    failures = _ep_failures(found, spec["plane"])
    records = [
        {
            "params": ep.params,
            "eigenvalue": [ep.eigenvalue.real, ep.eigenvalue.imag],
            "residual": ep.residual,
            "iterations": ep.iterations,
            "found_by": ep.found_by,
            "status": ep.status,
            "parent": None
            if ep.parent is None
            else {"params": ep.parent.params, "eigenvalue": [ep.parent.eigenvalue.real, ep.parent.eigenvalue.imag]},
        }
        for ep in [*found, *found.flagged]
    ]
    if args.json:
        print(
            json.dumps(
                {
                    "model": args.model,
                    "plane": list(spec["plane"]),
                    "fixed": fixed,
                    "eps": records,
                    "dps_without_eps": [
                        {"params": dp.params, "note": dp.note} for dp in found.diabolical_points if dp.note
                    ],
                },
                indent=1,
            )
        )
        return _failed("eps", failures)
    x, y = spec["plane"]
    print(f"{len(found)} EPs ({len(found.flagged)} flagged) of {args.model} in ({x}, {y}) with {fixed}")
    for ep in [*found, *found.flagged]:
        parent = (
            "flagged"
            if ep.parent is None
            else f"from DP at {x} = {ep.parent.params[x]:.8f}, {ep.parent.eigenvalue:.8f}"
        )
        print(
            f"  {x} = {ep.params[x]:>13.9f}  {y} = {ep.params[y]:>13.9f}  lambda = {ep.eigenvalue:.9f}  residual "
            f"{ep.residual:.1e}  {parent}"
        )
    return _failed("eps", failures)


def boundary_command(args: argparse.Namespace) -> int:
    """The stability boundary of a model in a parameter plane: a PNG of the plane shaded by the number of
    unstable eigenvalues with the flutter and divergence curves, or every curve point as JSON."""
    from .boundary import stability_boundary

    suffix = Path(args.output).suffix.lower()
    if suffix not in (".png", ".json"):
        raise _UsageError(f"-o must end in .png or .json, got {args.output!r}")
    _output_file(args.output, "-o")
    spec, family, given = _model(args.model, args.set, plane_free=False)
    plane = tuple(v.strip() for v in args.plane.split(","))
    if len(plane) != 2 or any(k not in family.params for k in plane) or plane[0] == plane[1]:
        raise _UsageError(
            f"--plane takes two different parameters of {args.model} ({', '.join(family.params)}), got {args.plane!r}"
        )
    if any(k in given for k in plane):
        raise _UsageError(f"--set names a parameter of the plane {plane}; give its range with --range NAME=A:B")
    fixed = {**{k: v for k, v in spec["fixed"].items() if k not in plane}, **given}
    window = {plane[0]: spec["window"][plane[0]]} if plane[0] in spec["window"] else {}
    for item in args.range:
        key, sep, text = item.partition("=")
        if not sep or key not in plane:
            raise _UsageError(f"--range takes NAME=A:B for a parameter of the plane {plane}, got {item!r}")
        window[key] = _range(text, f"--range {key}=")
    missing = [k for k in plane if k not in window]
    if missing:
        raise _UsageError(f"give the range of {missing[0]!r} with --range {missing[0]}=A:B")
    try:
        gx, gy = (int(v) for v in args.grid.split(","))
    except ValueError:
        raise _UsageError(f"--grid takes NX,NY (two integers), got {args.grid!r}") from None
    sb = stability_boundary(family, plane, fixed, window, grid=(gx, gy), progress=_progress(args))
    if suffix == ".json":
        record = lambda q: {
            "kind": q.kind,
            "params": q.params,
            "eigenvalue": [q.eigenvalue.real, q.eigenvalue.imag],
            "exact": q.exact,
        }
        Path(args.output).write_text(
            json.dumps(
                {
                    "model": args.model,
                    "plane": list(plane),
                    "fixed": fixed,
                    "window": {k: list(v) for k, v in window.items()},
                    "status": sb.status,
                    "message": sb.message,
                    "curves": [
                        {
                            "kind": c.kind,
                            "mode": c.mode,
                            "status": c.status,
                            "message": c.message,
                            "params": {k: v.tolist() for k, v in c.params.items()},
                            "omega": c.eigenvalue.imag.tolist(),
                            "special_points": [record(q) for q in c.special_points],
                        }
                        for c in sb.curves
                    ],
                },
                default=float,
                indent=1,
            )
        )
    else:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot

        ax = sb.plot()
        ax.set_title(f"{args.model}: stability boundary")
        ax.figure.savefig(args.output, dpi=120)
        matplotlib.pyplot.close(ax.figure)
    kinds = [c.kind for c in sb.curves]
    eps = sum(len(c.points("exceptional_point")) for c in sb.curves)
    print(
        f"{kinds.count('flutter')} flutter and {kinds.count('divergence')} divergence curves, {eps} EP(s) on them: "
        f"{args.output}"
    )
    return _failed("boundary", [] if sb.success else [sb.message])


def graph_command(args: argparse.Namespace) -> int:
    """The singularity graph of a model, written as GraphML or JSON (by suffix)."""
    from .graph import singularity_graph
    from .graphio import write_graph

    if Path(args.output).suffix.lower() not in (".graphml", ".json"):
        raise _UsageError(f"-o must end in .graphml or .json, got {args.output!r}")
    _output_file(args.output, "-o")
    spec, family, fixed = _model(args.model, args.set, plane_free=True)
    window = _window(spec, args)
    g = singularity_graph(
        family, spec["plane"], fixed, window, labels=spec["labels"], cuts=not args.no_cuts, progress=_progress(args)
    )
    write_graph(g, args.output)
    kinds = [a["kind"] for _, a in g.nodes(data=True)]
    print(f"{kinds.count('DP')} DPs, {kinds.count('EP')} EPs, {g.number_of_edges()} edges: {args.output}")
    return _failed("graph", _graph_failures(g))


def reproduce(args: argparse.Namespace) -> int:
    """Every figure of the paper as PNG, one singularity graph per model, and a table of the DPs and EPs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from problems import paper

    from .graph import singularity_graph
    from .graphio import write_graph
    from .progress import progress_bar

    if args.dpi < 1:
        raise _UsageError(f"--dpi must be a positive integer, got {args.dpi}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise _UsageError(f"--out {args.out!r} is a file; give a directory (it is created if missing)")
    if not out.parent.is_dir():
        raise _UsageError(f"--out {args.out!r}: the directory {str(out.parent)!r} does not exist; create it first")
    out.mkdir(exist_ok=True)
    graphs, failures = {}, []
    for name, spec in progress_bar(
        paper.MODELS.items(), desc="singularity graphs", progress=_progress(args), total=len(paper.MODELS)
    ):
        graphs[name] = singularity_graph(
            spec["family"](),
            spec["plane"],
            spec["fixed"],
            spec["window"],
            labels=spec["labels"],
            progress=_progress(args),
        )
        failures += _graph_failures(graphs[name], prefix=f"{name}: ")
        for suffix in (".graphml", ".json"):
            write_graph(graphs[name], out / f"{name}_graph{suffix}")
    for stem, figure in progress_bar(
        paper.FIGURES.items(), desc="figures", progress=_progress(args), total=len(paper.FIGURES)
    ):
        fig, _ = figure(graph=graphs["string"]) if stem in ("fig5_string", "fig7_complex_plane") else figure()
        fig.savefig(out / f"{stem}.png", dpi=args.dpi)
        plt.close(fig)
    print(f"figures and graphs written to {out}/:")
    for path in sorted(out.iterdir()):
        print(f"  {path.name}")
    print()
    for name, g in graphs.items():
        print("\n".join(paper.summary_rows(g, name)))
        print()
    return _failed("reproduce", failures)


def _parser() -> argparse.ArgumentParser:
    """The ``pathfollow`` command line: one sub-command per job."""
    parser = argparse.ArgumentParser(
        prog="pathfollow",
        description="Continuation of solution and eigenvalue branches, and the singularities where they meet.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_demo(sub)
    _add_model_commands(sub)
    _add_rotor(sub)
    return parser


def _add_demo(sub) -> None:
    """``demo``: the Bratu fold, or a model's Hopf points and codimension-two curves."""
    p_demo = sub.add_parser(
        "demo",
        help="continue the 1-D Bratu problem through its fold (or, with --model, a Hopf/fold example)",
        description="Without --model: the 1-D Bratu problem through its fold. --model brusselator, lorenz or "
        "catalytic: an equilibrium branch with its stability, its Hopf points (frequency, first Lyapunov "
        "coefficient l1) and folds, the Hopf (and fold) curve in a second parameter and its "
        "codimension-two points, each beside a closed form or MatCont's published value.",
    )
    p_demo.add_argument(
        "--model",
        choices=["bratu", "brusselator", "lorenz", "catalytic"],
        default="bratu",
        help="bratu (default): a fold; brusselator: a supercritical Hopf point and its curve B = 1 + A^2; "
        "lorenz: a subcritical Hopf point and its curve in (r, b); catalytic: folds, Hopf points, "
        "a cusp, Bogdanov-Takens and Bautin points (MatCont's tutorial model)",
    )
    p_demo.add_argument("--n", type=int, help="interior nodes (Bratu; default 200)")
    p_demo.add_argument("--u-max", type=float, help="stop where max u reaches this (Bratu; default 6)")
    p_demo.add_argument(
        "--max-steps",
        type=int,
        help="step budget (Bratu: default 500; other models: per branch and curve, default the model's)",
    )
    p_demo.add_argument("--ds-max", type=float, help="largest step (Bratu; default 0.5)")
    p_demo.add_argument("--save", metavar="FILE", help="write the branch to FILE (.npz or .json)")
    p_demo.add_argument("-o", "--output", metavar="FILE", help="a figure of the branch (and curves) as PNG")
    p_demo.add_argument("--quiet", action="store_true", help="no progress bar")
    p_demo.set_defaults(run=demo)


def _add_rotor(sub) -> None:
    """``rotor``: an FE rotor's Campbell diagram in engineering units."""
    p_rot = sub.add_parser(
        "rotor",
        help="an FE rotor's Campbell diagram in engineering units (PNG, CSV or NPZ)",
        description=rotor_command.__doc__,
    )
    p_rot.add_argument("model", help=f"a textbook rotor ({', '.join(_TEXTBOOK)}) or a matrix file (.npz, .mat, .mtx)")
    p_rot.add_argument("--span", default="0:4000", metavar="A:B", help="the speed range (default 0:4000)")
    p_rot.add_argument(
        "--speed-unit", choices=["rpm", "rad/s", "Hz"], default="rpm", help="of --span and the plot (default rpm)"
    )
    p_rot.add_argument(
        "--frequency-unit", choices=["Hz", "rad/s", "rpm"], default="Hz", help="of the output (default Hz)"
    )
    p_rot.add_argument("--modes", type=int, default=8, help="the lowest modes by frequency at the start (default 8)")
    p_rot.add_argument("--points", type=int, default=101, help="output speeds (default 101)")
    p_rot.add_argument(
        "--harmonics", default="1", metavar="H,...", help="excitation orders for critical speeds (default 1)"
    )
    p_rot.add_argument("--elements", type=int, help="shaft elements of a textbook rotor (default 6)")
    p_rot.add_argument("--out", required=True, metavar="FILE", help="campbell.png, campbell.csv or campbell.npz")
    p_rot.add_argument("--quiet", action="store_true", help="no progress bars")
    p_rot.set_defaults(run=rotor_command)


def _add_model_commands(sub) -> None:
    """``reproduce`` and the commands on a model of the paper (``campbell``, ``boundary``, ``eps``, ``graph``)."""
    p_rep = sub.add_parser(
        "reproduce", help="every figure of the paper (PNG), a singularity graph per model, a table of DPs and EPs"
    )
    p_rep.add_argument(
        "--out", default="pathfollow-figures", metavar="DIR", help="output directory (default pathfollow-figures)"
    )
    p_rep.add_argument("--dpi", type=int, default=120, help="figure resolution (default 120)")
    p_rep.add_argument("--quiet", action="store_true", help="no progress bars")
    p_rep.set_defaults(run=reproduce)

    def model_parser(name, help_text, run):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("model", help="rotor6, shaft or string")
        p.add_argument(
            "--set", action="append", default=[], metavar="NAME=VALUE", help="a parameter value (repeatable)"
        )
        p.add_argument("--quiet", action="store_true", help="no progress bars")
        p.set_defaults(run=run)
        return p

    p_cd = model_parser(
        "campbell", "a Campbell diagram of a model (PNG, or CSV/NPZ with every value exactly)", campbell_command
    )
    p_cd.add_argument("--param", help="the swept parameter (default the model's speed, Omega)")
    p_cd.add_argument("--span", metavar="A:B", help="its range (default the model's window)")
    p_cd.add_argument("--points", type=int, default=201, help="output values (default 201)")
    p_cd.add_argument("--out", required=True, metavar="FILE", help="campbell.png, campbell.csv or campbell.npz")
    p_sb = model_parser(
        "boundary", "the stability boundary of a model in a parameter plane (PNG or JSON)", boundary_command
    )
    p_sb.add_argument("--plane", required=True, metavar="P,Q", help="the two parameters, e.g. Omega,kappa")
    p_sb.add_argument(
        "--range",
        action="append",
        default=[],
        metavar="NAME=A:B",
        help="the window's range of a plane parameter (repeatable; the speed defaults to the model's)",
    )
    p_sb.add_argument("--grid", default="41,21", metavar="NX,NY", help="sampling grid (default 41,21)")
    p_sb.add_argument("-o", "--output", required=True, metavar="FILE", help="boundary.png or boundary.json")
    for name, help_text, run in (
        ("eps", "the EPs of a model and their parent DPs", eps_command),
        ("graph", "the singularity graph of a model (GraphML or JSON by suffix)", graph_command),
    ):
        p = model_parser(name, help_text, run)
        p.add_argument("--window", metavar="A:B", help="the range of the plane's first parameter for the DPs")
        p.add_argument("--frequency", metavar="F0:F1", help="the frequency range (Im lambda) for the DPs")
        if name == "eps":
            p.add_argument("--json", action="store_true", help="print JSON")
        else:
            p.add_argument("-o", "--output", required=True, metavar="FILE", help="graph.graphml or graph.json")
            p.add_argument("--no-cuts", action="store_true", help="skip the branch cuts (faster)")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pathfollow`` command."""
    parser = _parser()
    args = parser.parse_args(argv)
    if getattr(args, "n", None) is not None and args.n < 1:
        parser.error("--n must be at least 1")
    try:
        return args.run(args)
    except (_UsageError, InvalidInputError) as exc:
        print(f"pathfollow {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except PathfollowError as exc:
        print(f"pathfollow {args.command}: failed: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug: say so in one line, with where it happened, and fail
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        given = f" with --set {' '.join(args.set)}" if getattr(args, "set", None) else ""
        print(
            f"pathfollow {args.command}: internal error{given}: {type(exc).__name__}: {exc} "
            f"(at {Path(frame.filename).name}:{frame.lineno} in {frame.name}). This is a bug in pathfollow; "
            "please report it with the command line. Values far from the model's defaults may avoid it.",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
