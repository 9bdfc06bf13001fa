"""The generated C, compiled with the system C compiler, against CasADi.

A small C program includes ``whipple.h``, evaluates both generated functions
for parameter vectors read from standard input and prints the results; they
must equal the CasADi virtual machine's to 1e-14 relative.
"""

from __future__ import annotations

import shutil
import subprocess
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from strategies import random_bicycle

import bikecore

DRIVER = r"""
#include <stdio.h>
#include "whipple.h"

/* Read n, then n lines of 26 parameters and a speed; print M, C1, K0, K2
   (column-major) and A, B (column-major) with 17 significant digits. */
int main(void) {
    int n;
    if (scanf("%d", &n) != 1) return 1;
    for (int k = 0; k < n; ++k) {
        double p[26], v, out[16 + 16 + 8];
        for (int i = 0; i < 26; ++i) if (scanf("%lf", &p[i]) != 1) return 1;
        if (scanf("%lf", &v) != 1) return 1;
        const double* arg1[1] = {p};
        double* res1[4] = {out, out + 4, out + 8, out + 12};
        if (canonical_matrices(arg1, res1, 0, 0, 0)) return 2;
        const double* arg2[2] = {p, &v};
        double* res2[2] = {out + 16, out + 32};
        if (state_space(arg2, res2, 0, 0, 0)) return 2;
        for (int i = 0; i < 40; ++i) printf("%.17g ", out[i]);
        printf("\n");
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def driver(tmp_path_factory) -> Path:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler on this machine")
    folder = tmp_path_factory.mktemp("c")
    gen = resources.files("bikecore.generated")
    for name in ("whipple.c", "whipple.h"):
        (folder / name).write_text(gen.joinpath(name).read_text())
    (folder / "driver.c").write_text(DRIVER)
    exe = folder / "driver"
    subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe),
                    str(folder / "driver.c"), str(folder / "whipple.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    return exe


def test_compiled_c_matches_casadi(driver, benchmark):
    rng = np.random.default_rng(7)
    bikes = [bikecore.parameter_vector(benchmark)] + [
        bikecore.parameter_vector(random_bicycle(rng)) for _ in range(200)]
    speeds = rng.uniform(0, 12, len(bikes))
    lines = [str(len(bikes))] + [
        " ".join(repr(float(x)) for x in p) + f" {float(v)!r}" for p, v in zip(bikes, speeds)]
    run = subprocess.run([str(driver)], input="\n".join(lines) + "\n",
                         capture_output=True, text=True, check=True)
    rows = [np.array(line.split(), dtype=float) for line in run.stdout.splitlines()]
    assert len(rows) == len(bikes)
    for p, v, row in zip(bikes, speeds, rows):
        canon = bikecore.canonical_matrices(p)
        A, B = bikecore.state_space(p, v)
        expected = np.concatenate([m.T.ravel() for m in canon]
                                  + [A.T.ravel(), B.T.ravel()])
        scale = np.maximum(np.abs(expected), 1.0)
        np.testing.assert_array_less(np.abs(row - expected) / scale, 1e-14)
