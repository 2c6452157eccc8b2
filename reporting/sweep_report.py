"""Report of a viscosity sweep (Fig. 23): eta_r against the mean area fraction in A for the
150- and 225-particle systems (different markers) and the dilute ones, the 2D Einstein line
1 + 2 phi, Krieger-Dougherty and exponential fits, blocking standard errors (`fdm.production.statistics`)
and, where `reports/production_accuracy.json` exists, the systematic error of the fixed grid."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fdm import paper
from fdm.outputs import write_whole
from fdm.production.statistics import spread

SYSTEMATIC = os.path.join("reports", "production_accuracy.json")
BY_RADIUS = os.path.join("reports", "radius_accuracy.json")


def systematic(path=SYSTEMATIC):
    """The fixed grid's systematic error from the production-accuracy case, or None:
    (relative error, its spread, of_what) with of_what 'eta_r' (eta_r in A itself, Eqs. 28-29,
    when the reference had the region integrals of every configuration) or 'particle' (the
    particle part of the whole-domain stress: the error of eta_r is about it times eta_r - 1)."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        a = json.load(f)
    if a.get("eta_r_relative_error") is not None:
        return a["eta_r_relative_error"], a["eta_r_relative_error_std"], "eta_r", a
    return a["particle_relative_error"], a["particle_relative_error_std"], "particle", a


def systematic_from_runs(path):
    """`systematic()` of a method that has only per-run measurements (`cases.radius_accuracy_table`
    for the table model): every measured run is one phi band (its snapshots' phi range, mean and
    spread), the all-run value their mean and spread; None without the file or its runs."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        runs = sorted(json.load(f).get("runs") or [], key=lambda r: r["phi"])
    if not runs:
        return None
    e = np.array([r["eta_r_A"] for r in runs])
    bands = [{"phi": r["phi"], "phi_min": r.get("phi_min", r["phi"]), "phi_max": r.get("phi_max", r["phi"]),
              "mean": r["eta_r_A"], "std": r["eta_r_A_std"] if r["eta_r_A_std"] is not None else float("nan"),
              "n": r["snapshots"], "dev_mean": r["dev_A"],
              "dev_std": r["dev_A_std"] if r.get("dev_A_std") is not None else float("nan")} for r in runs]
    # a run of one snapshot has no spread of its own: it takes the largest of the runs that have
    # one (conservative), so that one new snapshot does not leave the corrected curve without an SE
    for key in ("std", "dev_std"):
        known = [b[key] for b in bands if b["n"] > 1 and np.isfinite(b[key])]
        for b in bands:
            if not np.isfinite(b[key]) and known:
                b[key], b[key + "_borrowed"] = max(known), True
    a = {"configurations": int(sum(r["snapshots"] for r in runs)), "of": f"{len(runs)} run" + ("s" if len(runs) > 1 else ""), "source": path,
         "eta_r_by_phi": bands}
    return float(e.mean()), (spread(e) if len(e) > 1 else float(bands[0]["std"])), "eta_r", a


def measured_by_run(path=BY_RADIUS):
    """{run name: {eta_r_A, dev_A, their _std, snapshots, radius, ...}} of the runs whose own
    configurations were solved by the reference (`cases.radius_accuracy`: the radii other than
    0.03; mean and spread over the run's snapshots), or {}. A file of one snapshot per run (no
    'runs' entry) reads as such, without a spread."""
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        a = json.load(f)
    if "runs" in a:
        return {r["name"]: r for r in a["runs"]}
    return {c["name"]: {**c, "snapshots": 1} for c in a["configs"]}


def run_systematic(r, sysm, measured=None, quantity="eta_r"):
    """(mean, spread, tag) of the relative systematic error of run `r`: its own configurations'
    mean error where `measured` (`measured_by_run`) has it (tag 'measured at R = ..., k
    snapshots'; the spread is the std over those snapshots, or the R = 0.03 snapshot-to-snapshot
    spread at r's phi where one snapshot has none of its own), else the R = 0.03 value at r's phi
    (`systematic_at`; tag 'extrapolated' beyond the bands, '' inside)."""
    m, sd = systematic_at(sysm, r["phi"], quantity)
    own = (measured or {}).get(r.get("run"))
    if own is not None and sysm[2] == "eta_r":
        k = "eta_r_A" if quantity == "eta_r" else "dev_A"
        n = own.get("snapshots", 1)
        own_sd = own.get(k + "_std")
        return (own[k], own_sd if own_sd is not None else sd,
                f"measured at R = {own['radius']:g}, {n} snapshot{'s' if n > 1 else ''}")
    bands = sysm[3].get("eta_r_by_phi") if sysm[2] == "eta_r" else None
    out = bands and not bands[0]["phi_min"] <= r["phi"] <= bands[-1]["phi_max"]
    return m, sd, "extrapolated" if out else ""


def systematic_at(sysm, phi, quantity="eta_r"):
    """(mean, std) of the relative systematic error at area fraction `phi` (scalar or array):
    the production-accuracy case's per-band values (`eta_r_by_phi`, bands of phi in A)
    interpolated linearly between the bands' mean phi and held beyond them; the all-configuration
    values where the case has no bands (or `phi` is None). quantity 'dev': the error of
    sigma_xx - sigma_yy in A instead of eta_r (NaN where the case has not measured it)."""
    m, sd, of, a = sysm
    bands = a.get("eta_r_by_phi") if of == "eta_r" else None
    if quantity == "dev":
        if not bands or phi is None or "dev_mean" not in bands[0]:
            s = a.get("settings", {}).get("fdm_h_off", {})
            return s.get("dev_A_mean", float("nan")), s.get("dev_A_std", float("nan"))
        keys = ("dev_mean", "dev_std")
    else:
        if not bands or phi is None:
            return m, sd
        keys = ("mean", "std")
    x = [b["phi"] for b in bands]
    return tuple(np.interp(phi, x, [b[k] for b in bands]) for k in keys)


def _scale(eta_r, sysm):
    """What a relative systematic error of `systematic()` multiplies: eta_r itself (of_what
    'eta_r') or the particle contribution eta_r - 1 ('particle')."""
    eta_r = np.asarray(eta_r)
    return eta_r if sysm[2] == "eta_r" else eta_r - 1.0


def near_contact_model(sweep):
    """The near-contact model of a sweep's runs ('table', 'cutoff', ...), None for the paper's
    method. The fixed grid's systematic error is measured per method: the paper's method in
    `SYSTEMATIC` / `BY_RADIUS`, another model in ``reports/production_accuracy_<model>.json`` /
    ``reports/radius_accuracy_<model>.json`` where they exist."""
    models = set()
    for _, c in getattr(sweep, "runs", []):
        lub = c.get("lubrication") or {}
        on = lub.get("enabled", bool(lub))
        models.add(lub.get("model", "table") if on else None)
    return models.pop() if len(models) == 1 else None


def systematic_sources(model):
    """(production-accuracy JSON, radius-accuracy JSON) of a method (`near_contact_model`)."""
    if model is None:
        return SYSTEMATIC, BY_RADIUS
    return (os.path.join("reports", f"production_accuracy_{model}.json"),
            os.path.join("reports", f"radius_accuracy_{model}.json"))


def _systematic_text(sysm, model=None):
    if sysm is None and model is not None:
        return (f"not yet measured for the {model!r} near-contact model of these runs (`{systematic_sources(model)[1]}`"
                " will hold it); the paper's method's values (`reports/radius_accuracy.md`) do not apply "
                "to them, so no column is corrected.")
    if sysm is None:
        return ("not yet measured (the production-accuracy case, `cases.production_accuracy`, adds it as gray bars); the "
                "single-disk particle stress at R = 0.03 on h = 0.01 is +1.3% (N_c 20) / +2.0% (N_c 19), "
                "reports/nc_convergence.md, and one 150-disk configuration is +1.5% against the reference.")
    m, sd, of, a = sysm
    what = "eta_r in A (Eqs. 28-29)" if of == "eta_r" else "the particle contribution eta_r - 1"
    if "source" in a:         # per-run measurements of this sweep's own runs (`systematic_from_runs`)
        txt = (f"{100 * m:+.2f}% +- {100 * sd:.2f}% of {what}: the mean and spread over the measured {a['of']} of "
               f"these (their own configurations, {a['configurations']} snapshots, fdm as the runs solve them against the reference, "
               f"`{a['source']}`)")
    else:
        txt = (f"{100 * m:+.2f}% +- {100 * sd:.2f}% of {what} over all {a['configurations']} of {a['of']} production "
               f"configurations (fdm at the production h against the reference, `{SYSTEMATIC}`)")
    bands = a.get("eta_r_by_phi") if of == "eta_r" else None
    if bands:
        txt += ("; it depends on phi: " + ", ".join(
            f"{100 * b['mean']:+.2f}% +- {100 * b['std']:.2f}% at phi {b['phi_min']:.2f}-{b['phi_max']:.2f} "
            f"({b['n']} configurations)" for b in bands)
            + ". Column 'systematic' and the gray bars: that error at the run's phi (interpolated between the "
              "bands, held beyond them and marked 'extrapolated' there), times eta_r; fdm - reference, so the "
              "reference value is eta_r minus it")
    return txt + "."


def _measured_text(a):
    """What 'measured at R = ...' means in the systematic column of analysis `a`."""
    if not a.measured:
        return ""
    src = systematic_sources(a.model)[1].replace(".json", ".md")
    own = (f" Measured at the run's own radius ({', '.join(sorted(a.measured))}; `{src}`): that run's own "
           "configurations against the reference (the mean over its snapshots, their spread as the uncertainty")
    if a.model is None:
        return own + ("; the R = 0.03 spread at its phi where one snapshot was measured), tagged 'measured at R = ..., "
                      "k snapshots'; the R = 0.03 values elsewhere.")
    return own + ("), tagged 'measured at R = ..., k snapshots'; a run not measured yet takes the measured runs' "
                  "values interpolated in phi (held beyond them, tagged 'extrapolated').")


def _systematic_cell(r, sysm, quantity="eta_r", measured=None):
    """Signed systematic error of a run's eta_r (quantity 'dev': of its sigma_xx - sigma_yy) and
    its spread (`run_systematic`)."""
    if sysm is None:
        return ""
    m, sd, tag = run_systematic(r, sysm, measured, quantity)
    if quantity == "dev":
        scale = r.get("sdiff", float("nan"))
    else:
        scale = float(_scale(r["eta_r"], sysm))
    if not np.isfinite(float(m) * scale):
        return ""
    return f"{float(m) * scale:+.4f} +- {float(sd) * scale:.4f}" + (f" ({tag})" if tag else "")


def corrected(r, sysm, measured=None):
    """Run `r` with the fixed grid's systematic error of eta_r removed (`run_systematic`): eta_r
    divided by 1 + mean, its SE combined with the spread."""
    m, sd, _ = run_systematic(r, sysm, measured)
    e = r["eta_r"] / (1.0 + m)
    return {**r, "eta_r": e, "eta_r_se": float(np.hypot(r["eta_r_se"], sd * e))}


def kd(phi, phi_m):
    """Krieger-Dougherty in 2D: (1 - phi/phi_m)^(-2 phi_m) (intrinsic viscosity 2)."""
    return (1.0 - phi / phi_m) ** (-2.0 * phi_m)


def expo(phi, b):
    """Exponential rise with the Einstein slope at 0: exp(2 phi + b phi^2)."""
    return np.exp(2.0 * phi + b * phi * phi)


class Fit(NamedTuple):
    """A one-parameter fit: the value, its standard error (inflated by the Birge ratio
    sqrt(chi^2/dof) when that exceeds 1: the model misses the points by more than their SEs),
    chi^2/dof, and the statistical SE alone (the points' SEs taken as exact)."""
    value: float
    se: float
    chi2_dof: float
    se_stat: float


def fit(phi, eta, se, model):
    """Weighted least-squares fit of one parameter (`Fit`), or None with fewer than two points."""
    from scipy.optimize import curve_fit

    if len(phi) < 2:
        return None
    p0, bounds = ((0.7,), (np.max(phi) * 1.01, 1.0)) if model is kd else ((3.0,), (-50.0, 200.0))
    try:
        p, cov = curve_fit(model, phi, eta, p0=p0, sigma=se, absolute_sigma=True, bounds=bounds)
    except (RuntimeError, ValueError):
        return None
    chi2 = float(np.sum(((eta - model(phi, p[0])) / se) ** 2)) / (len(phi) - 1)
    s = float(np.sqrt(cov[0, 0]))
    return Fit(float(p[0]), s * max(1.0, np.sqrt(chi2)), chi2, s)


def fit_kd_free(phi, eta, se):
    """Krieger-Dougherty with the intrinsic viscosity k free as well, (1 - phi/phi_m)^(-k phi_m)
    (k = 2 is Einstein's 2D value): ((phi_m, SE), (k, SE), chi^2/dof), SEs inflated by the Birge
    ratio as in `fit`; None with fewer than three points."""
    from scipy.optimize import curve_fit

    if len(phi) < 3:
        return None
    f = lambda x, pm, k: (1.0 - x / pm) ** (-k * pm)        # noqa: E731
    try:
        p, cov = curve_fit(f, phi, eta, p0=(0.7, 2.0), sigma=se, absolute_sigma=True,
                           bounds=((np.max(phi) * 1.01, 0.5), (1.0, 10.0)))
    except (RuntimeError, ValueError):
        return None
    chi2 = float(np.sum(((eta - f(phi, *p)) / se) ** 2)) / max(1, len(phi) - 2)
    s = np.sqrt(np.diag(cov)) * max(1.0, np.sqrt(chi2))
    return (float(p[0]), float(s[0])), (float(p[1]), float(s[1])), chi2


def versus_fit(r, f150):
    """(difference, combined SE) of run `r`'s eta_r against the 150-disk KD fit (phi_m, its SE):
    the run's SE, its phi SE through the fit's slope and the fit's own SE at that phi, in
    quadrature (derivatives by central differences)."""
    phi, (pm, spm) = r["phi"], tuple(f150)[:2]
    dphi, dpm = 1e-6, 1e-6 * pm
    slope = (kd(phi + dphi, pm) - kd(phi - dphi, pm)) / (2 * dphi)
    dfit = (kd(phi, pm + dpm) - kd(phi, pm - dpm)) / (2 * dpm)
    se = np.sqrt(r["eta_r_se"] ** 2 + (slope * r.get("phi_se", 0.0)) ** 2 + (dfit * spm) ** 2)
    return float(r["eta_r"] - kd(phi, pm)), float(se)


def versus_local(r, runs):
    """Model-free comparison of run `r` with the curve of `runs` (the 150-disk points): ln eta_r
    interpolated linearly in phi between the two points that bracket r's phi. Returns
    (interpolated eta_r, difference, combined SE, bracket width in phi) or None when r's phi is
    outside their range.
    The SE combines r's eta_r SE, the two points' eta_r SEs (weights 1 - t, t), and the phi SEs
    of all three through the chord's slope. The chord misses a curve ln eta = 2 phi + b phi^2 by
    at most b (Delta phi)^2 / 4 (relative; the report prints it with the fitted b)."""
    rs = sorted(runs, key=lambda q: q["phi"])
    phi = r["phi"]
    for a, b in zip(rs, rs[1:]):
        if a["phi"] <= phi <= b["phi"]:
            t = (phi - a["phi"]) / (b["phi"] - a["phi"])
            la, lb = np.log(a["eta_r"]), np.log(b["eta_r"])
            e = float(np.exp((1 - t) * la + t * lb))
            slope = (lb - la) / (b["phi"] - a["phi"])          # of ln eta_r
            var_l = ((1 - t) * a["eta_r_se"] / a["eta_r"]) ** 2 + (t * b["eta_r_se"] / b["eta_r"]) ** 2 \
                + (slope * r.get("phi_se", 0.0)) ** 2 + (slope * (1 - t) * a.get("phi_se", 0.0)) ** 2 \
                + (slope * t * b.get("phi_se", 0.0)) ** 2
            se = float(np.sqrt(r["eta_r_se"] ** 2 + e * e * var_l))
            return e, float(r["eta_r"] - e), se, float(b["phi"] - a["phi"])
    return None


class Trend(NamedTuple):
    """A weighted polynomial fit of eps_eff against phi: coefficients (value, SE) of phi^0, phi^1,
    ... (of phi^1, ... when the intercept is `fixed`), chi^2/dof (SEs not inflated), and the value
    at the paper's phi with its SE."""
    coef: list
    fixed: float | None
    chi2_dof: float
    at: tuple

    def powers(self, phi):
        """The fitted powers of `phi` (rows: phi^0 or phi^1 up to the degree)."""
        return _powers(phi, 0 if self.fixed is None else 1, len(self.coef) - (self.fixed is None))

    def curve(self, phi):
        """The fitted eps_eff at `phi`."""
        return (self.fixed or 0.0) + np.array([c for c, _ in self.coef]) @ self.powers(phi)


def _powers(phi, first, degree):
    return np.array([np.asarray(phi, float) ** k for k in range(first, degree + 1)])


def eps_eff_trend(runs, at=paper.PHI, degree=1, fixed=None):
    """Weighted (1/SE^2) polynomial of `degree` in phi through the eps_eff of `runs`, its value at
    phi = 0 held at `fixed` (the imposed rate: no disk in A) or free (None); a `Trend`, or None
    with too few usable runs for a chi^2."""
    use = [r for r in runs if np.isfinite(r.get("eps_eff_se", np.nan)) and r["eps_eff_se"] > 0]
    p0 = 0 if fixed is None else 1
    if len(use) < degree + 2 - p0:
        return None
    x = np.array([r["phi"] for r in use])
    y = np.array([r["eps_eff"] for r in use]) - (fixed or 0.0)
    s = np.array([r["eps_eff_se"] for r in use])
    A = _powers(x, p0, degree).T
    cov = np.linalg.inv(A.T @ (A / s[:, None] ** 2))
    c = cov @ (A.T @ (y / s ** 2))
    chi2 = float((((y - A @ c) / s) ** 2).sum() / (len(y) - len(c)))
    v = _powers(at, p0, degree)
    return Trend([(float(ci), float(np.sqrt(cov[i, i]))) for i, ci in enumerate(c)], fixed, chi2,
                 (float((fixed or 0.0) + v @ c), float(np.sqrt(v @ cov @ v))))


def _plot_eps_eff(plt, path, groups, style, done, x, lin, quad, eps):
    """eps_eff in A against phi: the finished runs with their SEs, the fits, the paper's point."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for g, rs in groups.items():
        rs = [r for r in rs if r in done]
        if rs:
            m, c, lab = style[g]
            ax.errorbar([r["phi"] for r in rs], [r["eps_eff"] for r in rs], yerr=[r["eps_eff_se"] for r in rs],
                        fmt=m, color=c, mfc=c if g != 225 else "white", capsize=3, label=lab)
    ax.plot(x, lin.curve(x), "k:", lw=0.9, label=f"straight line (chi^2/dof {lin.chi2_dof:.1f})")
    if quad is not None:
        ax.plot(x, quad.curve(x), "k-", lw=0.9, label=f"{eps:g} + b phi + c phi^2 (chi^2/dof {quad.chi2_dof:.1f})")
    ax.plot([paper.PHI], [paper.EPS_EFF], "r*", ms=10, label=f"paper: {paper.EPS_EFF:g} at phi {paper.PHI:g}")
    ax.set(xlabel="phi (mean area fraction in A)", ylabel="eps_eff in A", title="effective strain rate in A")
    ax.legend(fontsize=7)
    fig.tight_layout()
    try:
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    finally:
        plt.close(fig)


def _imposed_eps(sweep):
    """The imposed strain rate of the sweep's runs ([flow] eps), if they share one, else None."""
    eps = {float(d.get("flow", {}).get("eps", np.nan)) for _, d in getattr(sweep, "runs", None) or []}
    return eps.pop() if len(eps) == 1 and np.isfinite(next(iter(eps))) else None


def _verdict(z):
    return "consistent" if abs(z) < 2 else "different"


def _fit_text(p, name):
    infl = f", inflated by the Birge ratio {np.sqrt(p.chi2_dof):.2f} from {p.se_stat:.4f}" if p.chi2_dof > 1 else ""
    return f"{name} = {p.value:.4f} +- {p.se:.4f} (chi^2/dof {p.chi2_dof:.2f}{infl})"


def _groups(results):
    out = {}
    for r in results:
        g = r["n_particles"] if r["n_particles"] in (150, 225) else "dilute"
        out.setdefault(g, []).append(r)
    return out


def _mb(v):
    """MB as an integer, '-' where the run has not written it yet (memory.json comes at a chunk's end)."""
    return f"{v:.0f}" if np.isfinite(v) else "-"


def _memory_section(results):
    """Each run's peak RSS per step around step 50 and in its last 10% of steps, and at the end of
    its last chunk (empty for runs whose series has no rss_mb column)."""
    from fdm.production.memory import MAX_GROWTH

    have = [r for r in results if np.isfinite(r.get("rss_ref_mb", float("nan")))]
    if not have:
        return []
    L = ["", f"Memory per run (`rss_mb`, the peak RSS of each step; the gate asks the end within {MAX_GROWTH:.0%} of step 50):", "",
         "| run | steps | around step 50 [MB] | last 10% of steps [MB] | growth | end of the last chunk [MB] |",
         "|---|---|---|---|---|---|"]
    for r in have:
        L.append(f"| {r['run']} | {r['steps']} | {r['rss_ref_mb']:.0f} | {r['rss_last_mb']:.0f} | "
                 f"{100 * r['rss_growth']:+.1f}% | {_mb(r.get('rss_end_mb', float('nan')))} |")
    return L


def _plot_memory(plt, path, sweep, results):
    """rss_mb against step for every run with the column (the peak per step, a 10-step running
    maximum), each with its ceiling (1 + `MAX_GROWTH` times the peak around step 50). False if none has it."""
    from fdm.production.memory import MAX_GROWTH
    from fdm.production.run import read_series

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    drawn = False
    for i, r in enumerate(x for x in results if np.isfinite(x.get("rss_ref_mb", float("nan")))):
        csv = os.path.join(getattr(sweep, "output", ""), r["run"], "series.csv")
        if not os.path.exists(csv):
            continue
        s = read_series(csv)
        rss = np.asarray(s["rss_mb"], float)
        k = np.isfinite(rss)
        padded = np.concatenate([np.full(9, rss[k][0]), rss[k]])
        win = np.lib.stride_tricks.sliding_window_view(padded, 10).max(axis=1)
        ax.plot(np.asarray(s["step"])[k], win, color=f"C{i}", lw=1, label=r["run"])
        ax.axhline((1 + MAX_GROWTH) * r["rss_ref_mb"], color=f"C{i}", ls=":", lw=0.8)
        drawn = True
    if drawn:
        ax.set(xlabel="step", ylabel="peak RSS per step [MB] (10-step max)",
               title=f"memory along the runs (dotted: {1 + MAX_GROWTH:g} x the peak around step 50)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)
    return drawn


_STYLE = {150: ("o", "C0", "150 disks"), 225: ("s", "C1", "225 disks"), "dilute": ("^", "C2", "dilute (20-60 disks)")}
_KD, _EXPO = "Krieger-Dougherty (1 - phi/phi_m)^(-2 phi_m)", "exponential exp(2 phi + b phi^2)"


@dataclass
class SweepAnalysis:
    """What the viscosity-curve report shows, computed once from the runs' summaries
    (`analyse`); `write_report` only renders it."""

    sweep: object
    results: list
    target: int
    done: list
    model: object
    sysm: object
    measured: dict
    groups: dict
    use: list
    phi_u: np.ndarray
    eta_u: np.ndarray
    se_u: np.ndarray
    fits: dict
    eps: object
    quad: object
    free_q: object
    lin: object

    def corrected_fits(self):
        """KD and exponential fits of the finished points with their systematic removed."""
        cu = [corrected(r, self.sysm, self.measured) for r in self.use]
        ce, cs = np.array([r["eta_r"] for r in cu]), np.array([r["eta_r_se"] for r in cu])
        return [("KD " if f is kd else "exponential ") + _fit_text(q, "phi_m" if f is kd else "b")
                for f, q in ((kd, fit(self.phi_u, ce, cs, kd)), (expo, fit(self.phi_u, ce, cs, expo))) if q]


def analyse(sweep, results):
    """`SweepAnalysis` of a sweep's run summaries (finished runs, systematic error of the
    method, fits, eps_eff trends)."""
    target = getattr(sweep, "target_steps", sweep.n_steps)
    done = [r for r in results if r["steps"] >= target or r.get("stopped")]
    model = near_contact_model(sweep)
    src_band, src_runs = systematic_sources(model)
    sysm = systematic(src_band)
    if sysm is None and model is not None:
        sysm = systematic_from_runs(src_runs)
    measured = measured_by_run(src_runs) if (sysm is not None or model is not None) else {}
    use = [r for r in done if np.isfinite(r["eta_r_se"]) and r["eta_r_se"] > 0]
    phi_u, eta_u, se_u = (np.array([r[k] for r in use]) for k in ("phi", "eta_r", "eta_r_se"))
    fits = {_KD: (kd, fit(phi_u, eta_u, se_u, kd)), _EXPO: (expo, fit(phi_u, eta_u, se_u, expo))}
    eps = _imposed_eps(sweep)
    return SweepAnalysis(sweep, results, target, done, model, sysm, measured, _groups(results), use, phi_u, eta_u,
                         se_u, fits, eps, eps_eff_trend(done, degree=2, fixed=eps) if eps is not None else None,
                         eps_eff_trend(done, degree=2), eps_eff_trend(done))


def _plot_curve(plt, a, png):
    """eta_r against phi with the systematic bars, Einstein, the fits; returns the phi axis."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for g, rs in a.groups.items():
        m, c, lab = _STYLE[g]
        phi, eta, se = (np.array([r[k] for r in rs]) for k in ("phi", "eta_r", "eta_r_se"))
        fin = np.array([r in a.done for r in rs])
        ax.errorbar(phi, eta, yerr=se, fmt="none", ecolor=c, capsize=3)
        if fin.any():
            ax.plot(phi[fin], eta[fin], m, color=c, mfc=c if g != 225 else "white", label=lab)
        if (~fin).any():
            ax.plot(phi[~fin], eta[~fin], m, color=c, mfc="none", alpha=0.45, label=f"{lab}, PARTIAL")
        if a.sysm is not None:
            m_ = np.array([run_systematic(r, a.sysm, a.measured)[0] for r in rs])
            ax.errorbar(phi, eta, yerr=np.abs(m_) * _scale(eta, a.sysm), fmt="none", ecolor="gray", capsize=6, lw=0.6)
            if a.sysm[2] == "eta_r":
                ax.plot(phi, eta / (1.0 + m_), "x", color="gray", ms=4,
                        label="systematic removed" if g == next(iter(a.groups)) else None)
    allp = np.array([r["phi"] for r in a.results]) if a.results else np.array([0.3])
    x = np.linspace(0, max(0.05, float(np.nanmax(allp)) * 1.1), 200)
    ax.plot(x, 1 + 2 * x, "k--", lw=1, label="Einstein 2D: 1 + 2 phi")
    for (name, (f, p)), ls in zip(a.fits.items(), ("-", ":")):
        if p is not None:
            xx = x[x < 0.999 * p[0]] if f is kd else x
            ax.plot(xx, f(xx, p[0]), "k" + ls, lw=0.9, label=f"{name.split(' ')[0]} fit")
    ax.set(xlabel="phi (mean area fraction in A)", ylabel="eta_r", title="Fig. 23: relative viscosity")
    ax.legend(fontsize=7)
    fig.tight_layout()
    try:
        write_whole(png, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    finally:
        plt.close(fig)
    return x


def _intro_lines(a, command):
    sweep = a.sweep
    cmd = command or f".venv/bin/fdm sweep <sweep.toml> --report-only (sweep {sweep.name})"
    partial = [r for r in a.results if r not in a.done]
    L = [f"# Viscosity curve (Fig. 23): {sweep.name}\n", f"Regenerate from the committed run folders: `{cmd}`\n"]
    if partial:
        L.append("**PARTIAL**: " + ", ".join(f"{r['run']} ({r['steps']}/{a.target} steps)" for r in partial)
                 + ". Partial points are drawn hollow and pale and are left out of the fits.\n")
    else:
        L.append(f"All {len(a.results)} runs finished ({a.target} steps, or stopped by the SE rule).\n")
    stop = getattr(sweep, "stop", None)
    L += ["Means after the MSER-detected transient (`discarded` steps); standard errors by blocking "
          "(correlation-aware). Einstein 2D: eta_r = 1 + 2 phi." +
          (f" Early stop: a run may end at >= {stop['min_steps']} steps once SE(eta_r) <= "
           f"{100 * stop['stop_se']:.1f}% of eta_r (column 'stopped')." if stop else ""), "",
          "Systematic error of the fixed grid: " + _systematic_text(a.sysm, a.model) + _measured_text(a), ""]
    if getattr(sweep, "note", ""):
        L += ["Design (from the sweep file): " + " ".join(sweep.note.split()), ""]
    return L


def _table_lines(a):
    L = ["| run | disks | R | N_c | steps | stopped | phi | eta_r | systematic (fixed grid) | (eta_r - 1)/(2 phi) "
         "| eps_eff | sxx - syy | its systematic | d_h | d_v | overlaps/step | s/step |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(a.results, key=lambda r: ({150: 0, 225: 1}.get(r["n_particles"], 2), r["phi"])):
        L.append(f"| {r['run']} | {r['n_particles']} | {r['radius']:g} | {r.get('nc', '')} | {r['steps']} | "
                 f"{'yes' if r.get('stopped') else ''} | {r['phi']:.4f} +- {r['phi_se']:.4f} | "
                 f"{r['eta_r']:.4f} +- {r['eta_r_se']:.4f} | {_systematic_cell(r, a.sysm, measured=a.measured)} | "
                 f"{(r['eta_r'] - 1) / (2 * r['phi']):.3f} | "
                 f"{r['eps_eff']:.4f} +- {r['eps_eff_se']:.4f} | {r.get('sdiff', float('nan')):.4f} | "
                 f"{_systematic_cell(r, a.sysm, 'dev', a.measured)} | "
                 f"{r.get('d_h', float('nan')):.4f} | {r.get('d_v', float('nan')):.4f} | "
                 f"{r.get('overlaps_per_step', float('nan')):.2f} | {r['s_per_step']:.2f} |")
    return L + _memory_section(a.results)


def _fit_lines(a):
    L = ["", "## Fits (finished runs, weighted by 1/SE^2)", ""]
    for name, (f, p) in a.fits.items():
        L.append(f"- {name}: " + (_fit_text(p, "phi_m" if f is kd else "b") if p else "not enough finished points"))
    free = fit_kd_free(a.phi_u, a.eta_u, a.se_u)
    if free:
        (pm, spm), (k, sk), chi2 = free
        L.append(f"- Krieger-Dougherty with the intrinsic viscosity free, (1 - phi/phi_m)^(-k phi_m) (a diagnosis, "
                 f"not drawn): phi_m = {pm:.4f} +- {spm:.4f}, k = {k:.3f} +- {sk:.3f} (chi^2/dof {chi2:.2f}; "
                 "Einstein's 2D k is 2).")
    if a.sysm is not None and len(a.use) >= 2:
        L.append("- The same two fits with each point's fixed-grid systematic removed (divided by 1 + the column "
                 "'systematic', SE combined with its spread; not drawn): " + "; ".join(a.corrected_fits()) + ".")
    return L


def _versus_row(a, r, f150, fb, c150, fc, p150):
    """One row of the 225-against-150 table."""
    d, se = versus_fit(r, f150)
    loc = versus_local(r, p150)
    cell = "outside the 150-disk range"
    if loc is not None:
        e, dl, sl, width = loc
        cell = (f"{e:.4f} | {dl:+.4f} / {sl:.4f} = {dl / sl:+.1f} ({_verdict(dl / sl)}"
                + (f"; chord bound {100 * fb.value * width ** 2 / 4:.2f}%" if fb else "") + ")")
    cor = ""
    rc = None if a.sysm is None else corrected(r, a.sysm, a.measured)
    loc_c = None if rc is None else versus_local(rc, c150)
    if loc_c is not None:
        e, dl, sl, _ = loc_c
        cor = f"{e:.4f}: {dl:+.4f} / {sl:.4f} = {dl / sl:+.1f} ({_verdict(dl / sl)})"
    elif fc:                        # outside the 150 range: against the KD fit of the corrected 150 points
        dc, sc = versus_fit(rc, fc)
        cor = f"KD fit {kd(r['phi'], fc.value):.4f}: {dc:+.4f} / {sc:.4f} = {dc / sc:+.1f} ({_verdict(dc / sc)})"
    return (f"| {r['run']} | {r['phi']:.4f} | {r['eta_r']:.4f} +- {r['eta_r_se']:.4f} | "
            f"{kd(r['phi'], f150.value):.4f} | {d:+.4f} / {se:.4f} = {d / se:+.1f} "
            f"({_verdict(d / se)}) | {cell} | {cor} |")


def _versus_lines(a):
    L = ["", "## 225 against 150", ""]
    p150 = [r for r in a.groups.get(150, []) if r in a.done]
    p225 = [r for r in a.groups.get(225, []) if r in a.done]
    f150 = fit(np.array([r["phi"] for r in p150]), np.array([r["eta_r"] for r in p150]),
               np.array([r["eta_r_se"] for r in p150]), kd) if len(p150) >= 2 else None
    if not (f150 and p225):
        return L + ["Not yet decidable: it needs at least two finished 150-disk points and one finished 225-disk "
                    f"point (now {len(p150)} and {len(p225)})."]
    L.append(f"The 150-disk points alone, Krieger-Dougherty: {_fit_text(f150, 'phi_m')}. Residuals of the "
             "150-disk points against it, in their SEs: " + ", ".join(
                 f"{(r['eta_r'] - kd(r['phi'], f150.value)) / r['eta_r_se']:+.1f} (phi {r['phi']:.3f})"
                 for r in sorted(p150, key=lambda q: q["phi"])) + ".")
    L.append("")
    fb = a.fits[_EXPO][1]
    L += ["| 225-disk run | phi | eta_r | 150 KD fit | difference / combined SE | 150 points, ln eta_r "
          "interpolated | difference / combined SE | the same, fixed-grid systematic removed from all |",
          "|---|---|---|---|---|---|---|---|"]
    c150 = [] if a.sysm is None else [corrected(q, a.sysm, a.measured) for q in p150]
    fc = fit(np.array([q["phi"] for q in c150]), np.array([q["eta_r"] for q in c150]),
             np.array([q["eta_r_se"] for q in c150]), kd) if c150 else None
    L += [_versus_row(a, r, f150, fb, c150, fc, p150) for r in sorted(p225, key=lambda q: q["phi"])]
    return L + ["", "Combined SE: the run's SE, its phi SE through the curve's slope and the curve's own SE (the fit's, "
                "inflated by its Birge ratio; or the two bracketing points'); 'consistent' below 2 SE. The interpolation "
                "column is model-free; its chord bound is the most a chord of ln eta = 2 phi + b phi^2 (fitted b) "
                "can miss the curve between the bracketing points. Last column: every point divided by 1 + its "
                "systematic error (column 'systematic'; measured at the run's own radius where it is), its SE "
                "combined with that error's spread; a point with a systematic of its own moves relative to its "
                "neighbours only there; a point outside the 150-disk range is compared with the KD fit of the "
                "corrected 150-disk points."]


def _eps_lines(a):
    L = ["", "## eps_eff against phi", ""]
    quad, free_q, lin, eps = a.quad, a.free_q, a.lin, a.eps
    if lin is None:
        return L + ["Needs at least three finished runs."]
    if quad is not None:
        (b, sb), (c, sc) = quad.coef
        L.append(f"Weighted (1/SE^2) fit through the finished runs, held at the imposed eps = {eps:g} at phi = 0 "
                 f"(no disk in A): eps_eff = {eps:g} + ({b:+.4f} +- {sb:.4f}) phi + ({c:+.4f} +- {sc:.4f}) phi^2 "
                 f"(chi^2/dof {quad.chi2_dof:.2f}); at the paper's phi = {paper.PHI:g} it gives {quad.at[0]:.4f} +- "
                 f"{quad.at[1]:.4f} (the paper: {paper.EPS_EFF:g}).")
    if free_q is not None:
        (a0, sa0) = free_q.coef[0]
        lead = "Checks: the" if quad is not None else "Weighted (1/SE^2) fits through the finished runs: the"
        L.append(f"{lead} quadratic with its intercept free gives eps_eff(0) = {a0:.4f} +- {sa0:.4f} "
                 f"(chi^2/dof {free_q.chi2_dof:.2f}; value at {paper.PHI:g}: {free_q.at[0]:.4f} +- {free_q.at[1]:.4f}).")
    (c0, s0), (b, sb) = lin.coef
    L.append(f"{'The' if free_q is None else 'A'} straight line eps_eff = ({c0:.4f} +- {s0:.4f}) + ({b:+.4f} +- "
             f"{sb:.4f}) phi has chi^2/dof {lin.chi2_dof:.2f} (at {paper.PHI:g}: {lin.at[0]:.4f} +- {lin.at[1]:.4f})"
             + ("; the points bend below it." if lin.chi2_dof > 2 else "."))
    near = min(a.done, key=lambda r: abs(r["phi"] - paper.PHI))
    L.append(f"The run nearest the paper's phi, {near['run']} (phi {near['phi']:.4f}): eps_eff = "
             f"{near['eps_eff']:.4f} +- {near['eps_eff_se']:.4f}. "
             "The strain rate in A falls below the imposed eps as the disks take up more of A.")
    own = sorted((m_ for m_ in a.measured.values() if m_.get("eps_eff_A") is not None), key=lambda m_: m_["phi"])
    if own:
        L.append("These are fdm values; its own fixed-grid error of eps_eff, where measured at the run's radius "
                 "(`reports/radius_accuracy.md`), is " + ", ".join(
                     f"{100 * m_['eps_eff_A']:+.2f}% (phi {m_['phi']:.2f})" for m_ in own)
                 + ": fdm - reference, so the reference curve lies that much lower at the dense end.")
    return L


def write_report(sweep, results, command=None):
    """Write ``sweep.report`` (Markdown) and a PNG beside it (and the eps_eff PNG once three
    runs are finished): `analyse`, then render. Returns the report path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report = sweep.report
    os.makedirs(os.path.dirname(os.path.abspath(report)), exist_ok=True)
    png = os.path.splitext(report)[0] + ".png"
    a = analyse(sweep, results)
    x = _plot_curve(plt, a, png)
    png_eps = os.path.splitext(report)[0] + "_eps_eff.png" if a.lin is not None else None
    if png_eps:
        _plot_eps_eff(plt, png_eps, a.groups, _STYLE, a.done, x, a.lin, a.quad, a.eps)
    L = _intro_lines(a, command) + _table_lines(a) + _fit_lines(a) + _versus_lines(a) + _eps_lines(a)
    if png_eps:
        L += ["", f"![eps_eff vs phi]({os.path.basename(png_eps)})"]
    png_mem = os.path.splitext(report)[0] + "_memory.png"
    if _plot_memory(plt, png_mem, sweep, a.results):
        L += ["", f"![peak RSS per step along each run]({os.path.basename(png_mem)})", "",
              "(A sudden drop is a restart: a resumed run starts in a fresh process.)"]
    L += ["", f"![eta_r vs phi]({os.path.basename(png)})", "",
          "The paper finds the rise 'exponential' and the 225-disk results matching the 150-disk ones; it "
          f"reports eps_eff = {paper.EPS_EFF:g} at phi = {paper.PHI:g}. Box walls raise a single particle's stresslet (about 3% for "
          "R = 0.05 in L = 1); here the sample region A is surrounded by the B and C bands."]
    write_whole(report, "\n".join(L) + "\n")
    return report
