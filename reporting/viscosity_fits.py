"""The fixed grid's systematic error and the fits of a viscosity sweep (Fig. 23): the correction
measured by the production-accuracy cases (`reports/production_accuracy.json`, per run
`reports/radius_accuracy*.json`), Krieger-Dougherty and exponential fits with blocking standard
errors (`fdm.production.statistics`), the 225-against-150 comparisons, the eps_eff trends, and
`analyse`, which computes all of it once for the page (`reporting.pages.viscosity_sweep`)."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fdm import paper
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


def error_scale(eta_r, sysm):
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


def systematic_cell(r, sysm, quantity="eta_r", measured=None):
    """Signed systematic error of a run's eta_r (quantity 'dev': of its sigma_xx - sigma_yy) and
    its spread (`run_systematic`)."""
    if sysm is None:
        return ""
    m, sd, tag = run_systematic(r, sysm, measured, quantity)
    if quantity == "dev":
        scale = r.get("sdiff", float("nan"))
    else:
        scale = float(error_scale(r["eta_r"], sysm))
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


def imposed_eps(sweep):
    """The imposed strain rate of the sweep's runs ([flow] eps), if they share one, else None."""
    eps = {float(d.get("flow", {}).get("eps", np.nan)) for _, d in getattr(sweep, "runs", None) or []}
    return eps.pop() if len(eps) == 1 and np.isfinite(next(iter(eps))) else None


def verdict(z):
    return "consistent" if abs(z) < 2 else "different"


def fit_text(p, name):
    infl = f", inflated by the Birge ratio {np.sqrt(p.chi2_dof):.2f} from {p.se_stat:.4f}" if p.chi2_dof > 1 else ""
    return f"{name} = {p.value:.4f} +- {p.se:.4f} (chi^2/dof {p.chi2_dof:.2f}{infl})"


def groups(results):
    out = {}
    for r in results:
        g = r["n_particles"] if r["n_particles"] in (150, 225) else "dilute"
        out.setdefault(g, []).append(r)
    return out


KD, EXPO = "Krieger-Dougherty (1 - phi/phi_m)^(-2 phi_m)", "exponential exp(2 phi + b phi^2)"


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
        return [("KD " if f is kd else "exponential ") + fit_text(q, "phi_m" if f is kd else "b")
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
    fits = {KD: (kd, fit(phi_u, eta_u, se_u, kd)), EXPO: (expo, fit(phi_u, eta_u, se_u, expo))}
    eps = imposed_eps(sweep)
    return SweepAnalysis(sweep, results, target, done, model, sysm, measured, groups(results), use, phi_u, eta_u,
                         se_u, fits, eps, eps_eff_trend(done, degree=2, fixed=eps) if eps is not None else None,
                         eps_eff_trend(done, degree=2), eps_eff_trend(done))
