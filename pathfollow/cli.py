"""The ``pathfollow`` command."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .branch import Branch
from .continuation import Event, continuation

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
    args = parser.parse_args(argv)
    if getattr(args, "n", 1) < 1:
        parser.error("--n must be at least 1")
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
