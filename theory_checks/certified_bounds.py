"""Certified bounds enclose the truth: α's certified lower bound ≤ every sampled λ_min(∇²f_θ'), and
γ's, β's, G's certified upper bounds ≥ every sampled value (Section 8.1 constants, docs/cli-json.md)."""

import numpy as np

from regretlab.theory.constants import gradient_sup_at, hessian_extremes, jacobian_sup_at
from regretlab.theory.theorems import TheoremCheck

from .registry import claim


@claim("certified bounds >= sampled witnesses", ref="8.1")
def certified_bounds(ctx):
    if ctx.certified is None:
        return []
    s = ctx.system
    P = ctx.points(200 if ctx.mode == "quick" else 1000)
    lmin, lmax = hessian_extremes(s, P)
    values = {"alpha": np.nanmin(lmin), "gamma": np.nanmax(lmax), "beta": np.nanmax(jacobian_sup_at(s, P)[0]),
              "G": np.nanmax(gradient_sup_at(s, P)[0])}
    out = []
    for k, v in values.items():
        b = ctx.certified[k]
        if not b.certified:
            continue
        kind = "lower" if k == "alpha" else "upper"
        out.append(TheoremCheck(f"certified {k}", float(v), float(b.bound), True, f"{len(P)} samples", kind=kind))
    return out
