"""The same call gives the same result: ARPACK starts from a fixed vector, not a random one."""

import numpy as np

import pathfollow as pf
from problems import string


def test_a_sparse_diagram_is_the_same_every_time():
    fam = string.fd_family(200)
    runs = [
        pf.campbell(
            fam, "Omega", (0.0, 0.2), fixed={"d": 0.1, "k": 0.5}, k=6, shift=5j, p_eval=np.linspace(0.0, 0.2, 5)
        )
        for _ in range(3)
    ]
    for other in runs[1:]:
        assert [b.status for b in other.branches] == [b.status for b in runs[0].branches]
        for a, b in zip(runs[0].branches, other.branches):
            assert np.array_equal(a.eigenvalue, b.eigenvalue) and np.array_equal(a.eigenvector, b.eigenvector)
