"""The headline of the README figure (the study: `cases.paper_single`, whose ``make`` writes the
figure and its JSON in one solve): the Section 5 test's bulk stress and its particle part, and
fdm's error against the converged reference."""
from __future__ import annotations


def headline(data):
    """The particle contribution of fdm and its error against the reference (of the particle
    contribution, as the validation cases measure it)."""
    g, ref = data["grid"], data["reference"]
    out = (f"Section 5 test, fdm {g}x{g}, N_c = {data['nc']}: bulk xx {data['bulk_xx']:.6f}, particle xx "
           f"{data['particle_xx']:.6f} (residual {data['residual']:.1e})")
    if ref is not None:
        err = (data["bulk_xx"] - ref["bulk_xx"]) / ref["particle_xx"]
        out += f"; fdm - reference {100 * err:+.2f}% of the reference particle xx {ref['particle_xx']:.6f}"
    return out
