#!/usr/bin/env python3
"""Reference Sobol' indices of the default study, made independently of dispersion's estimator.

OpenTURNS draws the pick-freeze design (SobolIndicesExperiment: A, B, then A with column i
from B) over the default study's 13 independent inputs; `dispersion eval dualspin` evaluates
every row (this tool's model, the same f32 kernel as a run); OpenTURNS' Saltelli (first-order)
and Jansen (total) algorithms give the indices and their asymptotic 95% intervals. The margin
of Eq. 6, (alpha rho + beta1) lambda, takes lambda from the tool and the groups from the
inputs (Eqs. 1-3, 22).

    python3 tools/sobol_reference.py target/release/dispersion > tests/data/sobol_default_openturns.json

Needs openturns and numpy (pip install openturns numpy); used to make the test vector only.
"""
import json
import subprocess
import sys
import tempfile

import numpy as np
import openturns as ot

N = 50000
SEED = 20261224
NAMES = ["A1", "A2", "B1", "B2", "mA", "mB", "a", "b", "k", "c", "s", "Omega", "r"]


def distribution():
    """studies/dualspin_default.toml's [inputs], in slot order."""
    lognormal = lambda mean, sd: ot.LogNormalMuSigma(mean, sd, 0.0).getDistribution()
    return ot.JointDistribution([
        ot.Normal(60.0, 2.0), ot.Normal(260.0, 6.0), ot.Normal(560.0, 10.0), ot.Normal(340.0, 8.0),
        ot.Normal(350.0, 3.0), ot.Normal(450.0, 3.0), ot.Uniform(0.34, 0.36), ot.Uniform(0.14, 0.16),
        lognormal(1.0e5, 2.0e4), lognormal(2.0e4, 8.0e3), ot.Normal(0.0, 0.01), ot.Normal(6.2832, 0.05),
        ot.Triangular(0.0, 0.25, 1.0),
    ])


def main():
    tool = sys.argv[1]
    ot.RandomGenerator.SetSeed(SEED)
    x = np.array(ot.SobolIndicesExperiment(distribution(), N, False).generate())
    with tempfile.TemporaryDirectory() as tmp:
        cases, out = f"{tmp}/cases.csv", f"{tmp}/out.csv"
        np.savetxt(cases, x, delimiter=",", header=",".join(NAMES), comments="", fmt="%.17g")
        subprocess.run([tool, "eval", "dualspin", "--input", cases, "--output", out, "--backend", "cpu"], check=True)
        with open(out) as f:
            head = f.readline().strip().split(",")
        y = np.loadtxt(out, delimiter=",", skiprows=1)
    col = {name: y[:, i] for i, name in enumerate(head)}
    a1, a2, b1, b2, ma, mb, a, b, s, om = (x[:, NAMES.index(n)] for n in ["A1", "A2", "B1", "B2", "mA", "mB", "a", "b", "s", "Omega"])
    m = ma * mb / (ma + mb)
    j = a2 + b2 + m * (a + b) ** 2
    alpha, beta1, rho = (a1 + b1) / j, b1 / j, s / om
    outputs = {
        "T_abs_min": col["T_abs_min"],
        "g_eq6_unstable": (alpha * rho + beta1) * col["lambda"],
    }
    result = {"source": "tools/sobol_reference.py", "openturns": ot.__version__, "rows": N, "seed": SEED, "inputs": NAMES, "outputs": {}}
    xs = ot.Sample(x)
    for name, v in outputs.items():
        ys = ot.Sample(v.reshape(-1, 1))
        first = ot.SaltelliSensitivityAlgorithm(xs, ys, N)
        total = ot.JansenSensitivityAlgorithm(xs, ys, N)
        fi, ti = first.getFirstOrderIndicesInterval(), total.getTotalOrderIndicesInterval()
        result["outputs"][name] = {
            "first": list(first.getFirstOrderIndices()),
            "first_ci95": [list(fi.getLowerBound()), list(fi.getUpperBound())],
            "total": list(total.getTotalOrderIndices()),
            "total_ci95": [list(ti.getLowerBound()), list(ti.getUpperBound())],
        }
    json.dump(result, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
