"""The ``pathfollow`` command."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .branch import Branch
from .continuation import Event, continuation
from .errors import InvalidInputError

__all__ = ["main"]


def _table(branch: Branch) -> str:
    rows = [f"{'kind':<14}{'p':>22}{'max|x|':>14}{'index':>7}  status"]
    for q in branch.special_points:
        rows.append(f"{q.kind:<14}{q.p:>22.15g}{np.max(np.abs(q.x)):>14.6g}{q.index:>7}  {q.status}")
    return "\n".join(rows)


def demo(args: argparse.Namespace) -> int:
    """Continue the 1-D Bratu problem through its fold up to ``max u = u_max`` and print a summary."""
    from problems.bratu import FOLD_1D, bratu

    problem = bratu(args.n)
    u_max = Event(lambda u, p: np.max(u) - args.u_max, name=f"max u = {args.u_max:g}", terminal=True)
    branch = continuation(
        problem.F, problem.x0, 0.0, (0.0, 4.0), jac=problem.jac, events=[u_max], ds=0.1, ds_max=args.ds_max,
        max_steps=args.max_steps, progress=False if args.quiet else None,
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
    return 0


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


def _range(text: str, what: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(":"))
    except ValueError:
        raise _UsageError(f"{what} takes A:B (two numbers), got {text!r}") from None
    return a, b


def _window(spec, args) -> dict:
    window = dict(spec["window"])
    if args.window:
        window[spec["plane"][0]] = _range(args.window, "--window")
    if args.frequency:
        window["frequency"] = _range(args.frequency, "--frequency")
    return window


def campbell_command(args: argparse.Namespace) -> int:
    """A Campbell diagram of a model (parameters not set take their defaults: the unperturbed model):
    PNG (the diagram over the decay rates) or CSV/NPZ (exact)."""
    from .campbell import campbell

    spec, family, fixed = _model(args.model, args.set, plane_free=False)
    param = args.param or spec["plane"][0]
    if param not in family.params:
        raise _UsageError(f"unknown parameter {param!r} for {args.model}; its parameters are {', '.join(family.params)}")
    fixed.pop(param, None)
    span = _range(args.span, "--span") if args.span else spec["window"][spec["plane"][0]]
    suffix = Path(args.out).suffix.lower()
    if suffix not in (".png", ".csv", ".npz"):
        raise _UsageError(f"--out must end in .png, .csv or .npz, got {args.out!r}")
    cd = campbell(family, param, span, fixed, p_eval=np.linspace(*span, args.points), progress=False if args.quiet else None)
    if suffix == ".png":
        cd.plot().savefig(args.out, dpi=150)
    else:
        cd.save(args.out)
    print(f"{len(cd.branches)} branches over {param} in [{span[0]:g}, {span[1]:g}] with {fixed}: {args.out}")
    for c in cd.crossings:
        if c.kind == "crossing":
            print(f"  DP  {param} = {c.p:.10f}  lambda = {c.eigenvalue:.10f}  branches {c.branches}  {c.signature or ''}")
    for e in cd.stability_events:
        print(f"  {e.kind:<10}{param} = {e.p:.10f}  lambda = {e.eigenvalue:.10f}  branch {e.branch}")
    return 0


def eps_command(args: argparse.Namespace) -> int:
    """The EPs of a model in its plane, each with its parent DP (table, or JSON with --json)."""
    from .epsearch import find_eps

    spec, family, fixed = _model(args.model, args.set, plane_free=True)
    found = find_eps(family, spec["plane"], fixed, _window(spec, args), progress=False if args.quiet else None)
    records = [
        {"params": ep.params, "eigenvalue": [ep.eigenvalue.real, ep.eigenvalue.imag], "residual": ep.residual,
         "iterations": ep.iterations, "found_by": ep.found_by,
         "parent": None if ep.parent is None else {"params": ep.parent.params, "eigenvalue": [ep.parent.eigenvalue.real, ep.parent.eigenvalue.imag]}}
        for ep in [*found, *found.flagged]
    ]
    if args.json:
        print(json.dumps({"model": args.model, "plane": list(spec["plane"]), "fixed": fixed, "eps": records,
                          "dps_without_eps": [{"params": dp.params, "note": dp.note} for dp in found.diabolical_points if dp.note]}, indent=1))
        return 0
    x, y = spec["plane"]
    print(f"{len(found)} EPs ({len(found.flagged)} flagged) of {args.model} in ({x}, {y}) with {fixed}")
    for ep in [*found, *found.flagged]:
        parent = "flagged" if ep.parent is None else f"from DP at {x} = {ep.parent.params[x]:.8f}, {ep.parent.eigenvalue:.8f}"
        print(f"  {x} = {ep.params[x]:>13.9f}  {y} = {ep.params[y]:>13.9f}  lambda = {ep.eigenvalue:.9f}  residual {ep.residual:.1e}  {parent}")
    return 0


def graph_command(args: argparse.Namespace) -> int:
    """The singularity graph of a model, written as GraphML or JSON (by suffix)."""
    from .graph import singularity_graph
    from .graphio import write_graph

    if Path(args.output).suffix.lower() not in (".graphml", ".json"):
        raise _UsageError(f"-o must end in .graphml or .json, got {args.output!r}")
    spec, family, fixed = _model(args.model, args.set, plane_free=True)
    g = singularity_graph(family, spec["plane"], fixed, _window(spec, args), labels=spec["labels"], cuts=not args.no_cuts,
                          progress=False if args.quiet else None)
    write_graph(g, args.output)
    kinds = [a["kind"] for _, a in g.nodes(data=True)]
    print(f"{kinds.count('DP')} DPs, {kinds.count('EP')} EPs, {g.number_of_edges()} edges: {args.output}")
    return 0


def reproduce(args: argparse.Namespace) -> int:
    """Every figure of the paper as PNG, one singularity graph per model, and a table of the DPs and EPs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from problems import paper

    from .graph import singularity_graph
    from .graphio import write_graph

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    graphs = {}
    for name, spec in tqdm(paper.MODELS.items(), desc="singularity graphs", disable=True if args.quiet else None):
        graphs[name] = singularity_graph(spec["family"](), spec["plane"], spec["fixed"], spec["window"], labels=spec["labels"],
                                         progress=False)
        for suffix in (".graphml", ".json"):
            write_graph(graphs[name], out / f"{name}_graph{suffix}")
    for stem, figure in tqdm(paper.FIGURES.items(), desc="figures", disable=True if args.quiet else None):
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
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pathfollow`` command."""
    parser = argparse.ArgumentParser(
        prog="pathfollow",
        description="Continuation of solution and eigenvalue branches, and the singularities where they meet.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="continue the 1-D Bratu problem through its fold and print a summary")
    p_demo.add_argument("--n", type=int, default=200, help="interior nodes (default 200)")
    p_demo.add_argument("--u-max", type=float, default=6.0, help="stop where max u reaches this (default 6)")
    p_demo.add_argument("--max-steps", type=int, default=500, help="step budget (default 500)")
    p_demo.add_argument("--ds-max", type=float, default=0.5, help="largest step (default 0.5)")
    p_demo.add_argument("--save", metavar="FILE", help="write the branch to FILE (.npz or .json)")
    p_demo.add_argument("--quiet", action="store_true", help="no progress bar")
    p_demo.set_defaults(run=demo)

    p_rep = sub.add_parser("reproduce", help="every figure of the paper (PNG), a singularity graph per model, a table of DPs and EPs")
    p_rep.add_argument("--out", default="pathfollow-figures", metavar="DIR", help="output directory (default pathfollow-figures)")
    p_rep.add_argument("--dpi", type=int, default=120, help="figure resolution (default 120)")
    p_rep.add_argument("--quiet", action="store_true", help="no progress bars")
    p_rep.set_defaults(run=reproduce)

    def model_parser(name, help_text, run):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("model", help="rotor6, shaft or string")
        p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a parameter value (repeatable)")
        p.add_argument("--quiet", action="store_true", help="no progress bars")
        p.set_defaults(run=run)
        return p

    p_cd = model_parser("campbell", "a Campbell diagram of a model (PNG, or CSV/NPZ with every value exactly)", campbell_command)
    p_cd.add_argument("--param", help="the swept parameter (default the model's speed, Omega)")
    p_cd.add_argument("--span", metavar="A:B", help="its range (default the model's window)")
    p_cd.add_argument("--points", type=int, default=201, help="output values (default 201)")
    p_cd.add_argument("--out", required=True, metavar="FILE", help="campbell.png, campbell.csv or campbell.npz")
    for name, help_text, run in (("eps", "the EPs of a model and their parent DPs", eps_command),
                                 ("graph", "the singularity graph of a model (GraphML or JSON by suffix)", graph_command)):
        p = model_parser(name, help_text, run)
        p.add_argument("--window", metavar="A:B", help="the range of the plane's first parameter for the DPs")
        p.add_argument("--frequency", metavar="F0:F1", help="the frequency range (Im lambda) for the DPs")
        if name == "eps":
            p.add_argument("--json", action="store_true", help="print JSON")
        else:
            p.add_argument("-o", "--output", required=True, metavar="FILE", help="graph.graphml or graph.json")
            p.add_argument("--no-cuts", action="store_true", help="skip the branch cuts (faster)")
    args = parser.parse_args(argv)
    if getattr(args, "n", 1) < 1:
        parser.error("--n must be at least 1")
    try:
        return args.run(args)
    except (_UsageError, InvalidInputError) as exc:
        print(f"pathfollow {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
