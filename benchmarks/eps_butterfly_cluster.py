"""Benchmark: the string's EP butterfly, serial against a dask LocalCluster of 2 worker processes.

The butterfly (Fig. 5b) is the EPs in the (Omega, k) plane that unfold, under damping d, from the DPs
(s11) of the exact string; its wings are the n = 1 DPs, the crossings of ``lam_1^+ = i (1 + Omega)`` with
``lam_m^- = i m (1 - Omega)`` at ``Omega_0 = (m - 1) / (m + 1)``, crowding towards Omega = 1 as m grows.
Here every wing for m = 2 .. m_max (at most 200), d = 0.01: one :func:`pathfollow.find_eps` per DP, in a
window around it, the base diagram following only its two branches (``string.crossing_window``), run by
:func:`pathfollow.survey_eps` serially (``executor=None``) and on a ``distributed.Client`` of a
``LocalCluster(n_workers=2, threads_per_worker=1, processes=True)``. The two results are checked to be
identical, number for number. Each DP unfolds into two EPs near (s16).

The work grows with m: the base diagram steps along ``lam_m^-`` with arclength steps of about ``1e-6``
in Omega near Omega = 1 (about 4000 steps at m = 200), so a task costs from ~0.05 s (m = 2) to ~1.5 s
(m = 200). ``verify=False``: the verification of each EP (its continuation back to zero amplitude) runs
out of its fixed step budget for m >= ~100 at d = 0.01 (and at smaller m for larger d), marking those DPs
"not_found"; without it Newton from the first-order prediction converges for every m <= 200.

A second, smaller part: Fig. 5's own search, one :func:`pathfollow.find_eps` over the window Omega in
[0, 0.99], Im lam in [0, 4] of ``string.family()`` (|n| <= 6, d = 0.3: 16 DPs, 32 EPs), serial against
``find_eps(..., executor=client)``, which computes the base diagram here and runs the work per DP as one
task per DP (Amdahl: the diagram, about a third of the time, stays serial).

Run: ``pip install "pathfollow[cluster]"; python benchmarks/eps_butterfly_cluster.py [m_max] [--workers N]``
(default m_max = 130, about a minute serial on one core of these machines; 200 for every wing). The
cluster's start-up is timed apart from the survey. The cores may be shared: the benchmark prints how many
cores other processes used during each run (from /proc/stat) and the speed-up the CPU times imply with a
core per worker (serial CPU / the busier worker's CPU), beside the measured one.
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import pathfollow as pf
from problems import string

D = 0.01


def busy_cpu_seconds() -> float:
    """CPU seconds used by every process on the machine so far (from /proc/stat; 0 where it does not exist)."""
    try:
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except OSError:
        return 0.0
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def butterfly_tasks(m_max: int):
    windows, per_task = [], []
    for m in range(2, m_max + 1):
        window, start = string.crossing_window(1, 1, m, -1)
        windows.append(window)
        per_task.append({"start": start})
    return windows, per_task


def survey(executor, m_max: int):
    windows, per_task = butterfly_tasks(m_max)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pf.PathfollowWarning)
        t0, c0, b0 = time.perf_counter(), time.process_time(), busy_cpu_seconds()
        result = pf.survey_eps(
            string.family(),
            ("Omega", "k"),
            {"d": D},
            windows,
            per_task=per_task,
            executor=executor,
            verify=False,
            max_steps=20000,
        )
        return result, time.perf_counter() - t0, time.process_time() - c0, busy_cpu_seconds() - b0


def fig5_search(executor):
    """Fig. 5b's search: every DP of the exact string (|n| <= 6) in one window, d = 0.3."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pf.PathfollowWarning)
        t0 = time.perf_counter()
        result = pf.find_eps(
            string.family(),
            ("Omega", "k"),
            {"d": 0.3, "mu": 0.0},
            {"Omega": (0.0, 0.99), "frequency": (0.0, 4.0)},
            progress=False,
            executor=executor,
        )
        return result, time.perf_counter() - t0


def fingerprint(result):
    """Every DP and EP number of the survey, for an exact comparison."""
    out = []
    for search in result:
        for dp in search.diabolical_points:
            out.append((dp.params["Omega"], dp.eigenvalue, dp.status, dp.note))
        for ep in search:
            out.append(
                (
                    ep.params["Omega"],
                    ep.params["k"],
                    ep.eigenvalue,
                    ep.residual,
                    ep.iterations,
                    ep.eigenvector.tobytes(),
                    ep.generalized_eigenvector.tobytes(),
                )
            )
    return out


def main(m_max: int = 130, workers: int = 2) -> None:
    if not 2 <= m_max <= 200:
        raise SystemExit("m_max must be in 2 .. 200")
    from distributed import Client, LocalCluster

    print(f"{os.cpu_count()} cores")
    serial, t_serial, cpu_serial, busy_serial = survey(None, m_max)
    dps = [dp for s in serial for dp in s.diabolical_points]
    eps = [ep for s in serial for ep in s]
    statuses = {k: sum(dp.status == k for dp in dps) for k in sorted({dp.status for dp in dps})}
    print(
        f"string butterfly, n = 1 wings m = 2..{m_max}, d = {D}: {len(serial)} windows, {len(dps)} DPs {statuses}, "
        f"{len(eps)} EPs"
    )
    far = max(
        abs(ep.params["Omega"] - O) + abs(ep.params["k"] - k)
        for s, m in zip(serial, range(2, m_max + 1))
        for ep in s
        for O, k in [
            min(
                string.exceptional_points(1, m, 1, D),
                key=lambda q: abs(q[0] - ep.params["Omega"]) + abs(q[1] - ep.params["k"]),
            )
        ]
    )
    print(f"  largest distance of an EP from (s16): {far:.2e} (first order in d)")
    print(
        f"serial (executor=None):               {t_serial:7.2f} s  (CPU {cpu_serial:.2f} s; other processes on the "
        f"machine used {(busy_serial - cpu_serial) / t_serial:.2f} cores meanwhile)"
    )
    t0 = time.perf_counter()
    with (
        LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        t_start = time.perf_counter() - t0
        before = client.run(time.process_time)
        parallel, t_parallel, cpu_client, busy_parallel = survey(client, m_max)
        after = client.run(time.process_time)
        fig5_serial, t5_serial = fig5_search(None)
        fig5_parallel, t5_parallel = fig5_search(client)
    busy = [after[w] - before[w] for w in sorted(before)]
    others = (busy_parallel - sum(busy) - cpu_client) / t_parallel
    print(
        f"dask LocalCluster, {workers} workers:         {t_parallel:7.2f} s  (+ {t_start:.2f} s to start the cluster; "
        f"CPU per worker {', '.join(f'{b:.2f}' for b in busy)} s, client and scheduler {cpu_client:.2f} s; other "
        f"processes used {others:.2f} cores meanwhile)"
    )
    print(
        f"speed-up: {t_serial / t_parallel:.2f} x ({t_serial / (t_parallel + t_start):.2f} x with the start-up), "
        f"on {workers} workers; {cpu_serial / max(busy):.2f} x if each worker had a core of its own "
        "(serial CPU / the busier worker's CPU)"
    )
    same = fingerprint(parallel) == fingerprint(serial)
    print(f"results identical to serial, in order: {same}")
    same5 = fingerprint([fig5_parallel]) == fingerprint([fig5_serial])
    print(
        f"Fig. 5's window (one find_eps, {fig5_serial.message}): serial {t5_serial:.2f} s, "
        f"find_eps(executor=client) {t5_parallel:.2f} s, speed-up {t5_serial / t5_parallel:.2f} x; identical: {same5}"
    )
    if not (same and same5):
        raise SystemExit(1)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    n_workers = int(sys.argv[sys.argv.index("--workers") + 1]) if "--workers" in sys.argv else 2
    if "--workers" in sys.argv:
        args.remove(str(n_workers))
    main(int(args[0]) if args else 130, n_workers)
