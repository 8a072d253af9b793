#!/usr/bin/python3
"""Independent reference for fit_scipy_reference_test.cpp: the thermal model of docs/fit-json.md
fitted with scipy.optimize.least_squares, sigma with and without the temperature-noise term.

Nothing here comes from ATS's C++: the lag is scipy.signal.lsim of dT/dt = (T_case - T)/tau with
a linearly interpolated input (first-order hold), started at T_0 = T_case(0); the Jacobian is
scipy's 3-point finite differences; the hysteresis branch is the documented rule (two one-sided
rates over +-window_s of the model temperature, both beyond the deadband); least_squares is
polished by Gauss-Newton steps on a central-difference Jacobian; the temperature-noise
covariance is built from dense matrices: W = dT/dc (lsim of unit readings; the sampling step
must be constant), G = df/dT,
    C = s2*A^-1 + st^2*A^-1 J'G W W'G J A^-1,  A = J'J,
    s2 = (SSR - st^2*(tr(G W W' G) - tr(A^-1 J'G W W'G J)))/(N - p).

Input: a float64 little-endian file of records (time_s, output, input_g, case_temp_c, device_temp_c
or NaN). Arguments: IN OUT --bias-order N --sf-order M --t-ref C [--tau-min S --tau-max S]
[--hysteresis] [--temp-noise-c C] [--window-s S] [--deadband C_PER_MIN]. Writes OUT as JSON:
{"names": [...], "value": [...], "sigma": [...], "sigma_eiv": [...], "ssr": x, "gradient_rel": x}
in physical units (b_k g/degC^k, K1_ref output/g, s_k 1/degC^k, tau s, h g).
"""
import argparse
import json
import math

import numpy as np
from scipy import optimize, signal


def lagged(t, c, tau):
    """T_i for a first-order lag with first-order-hold input (T_0 = c_0); tau <= 0: T = c."""
    if tau <= 0.0:
        return c.copy()
    sys = signal.StateSpace([[-1.0 / tau]], [[1.0 / tau]], [[1.0]], [[0.0]])
    _, y, _ = signal.lsim(sys, U=c, T=t - t[0], X0=[c[0]], interp=True)
    return np.asarray(y, dtype=float).reshape(-1)


def branch_of(t, temp, window_s, deadband):
    """+1 / -1 where the rates before and after (over +-window_s) are both beyond the deadband."""
    lo = np.searchsorted(t, t - window_s, side="left")
    hi = np.searchsorted(t, t + window_s, side="right") - 1
    with np.errstate(invalid="ignore", divide="ignore"):
        back = np.where(t > t[lo], (temp - temp[lo]) / (t - t[lo]) * 60.0, np.nan)
        fwd = np.where(t[hi] > t, (temp[hi] - temp) / (t[hi] - t) * 60.0, np.nan)
    sign = lambda r: np.where(r > deadband, 1.0, np.where(r < -deadband, -1.0, 0.0))
    sb, sf = sign(back), sign(fwd)
    both = np.where(sb == sf, sb, 0.0)
    return np.where(np.isnan(back), sf, np.where(np.isnan(fwd), sb, both))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("inp")
    ap.add_argument("out")
    ap.add_argument("--bias-order", type=int, required=True)
    ap.add_argument("--sf-order", type=int, required=True)
    ap.add_argument("--t-ref", type=float, required=True)
    ap.add_argument("--tau-min", type=float, default=1.0)
    ap.add_argument("--tau-max", type=float, default=7200.0)
    ap.add_argument("--hysteresis", action="store_true")
    ap.add_argument("--temp-noise-c", type=float, default=0.0)
    ap.add_argument("--window-s", type=float, default=120.0)
    ap.add_argument("--deadband", type=float, default=0.05)
    a = ap.parse_args()
    n, m = a.bias_order, a.sf_order
    rec = np.fromfile(a.inp, dtype="<f8").reshape(-1, 5)
    t, y, ai, case_c, dev_c = (rec[:, k].copy() for k in range(5))
    device = bool(np.all(np.isfinite(dev_c)))
    read = dev_c if device else case_c
    scale = max(np.max(np.abs(read - a.t_ref)), 1e-6)
    k1s = np.polyfit(ai, y, 1)[0]  # output per g, to put every parameter near 1
    ys = y / k1s

    def temperature(tau):
        return read.copy() if device else lagged(t, case_c, tau)

    def unpack(x):
        beta = x[: n + 1]
        k1 = x[n + 1]
        sig = x[n + 2 : n + 2 + m]
        rest = x[n + 2 + m :]
        tau = 0.0 if device else rest[0] * 1000.0
        h = rest[-1] if a.hysteresis else 0.0
        return beta, k1, sig, tau, h

    def model(x, temp=None):
        beta, k1, sig, tau, h = unpack(x)
        if temp is None:
            temp = temperature(tau)
        u = (temp - a.t_ref) / scale
        b = np.polynomial.polynomial.polyval(u, beta)
        s = 1.0 + np.polynomial.polynomial.polyval(u, np.concatenate(([0.0], sig)))
        br = branch_of(t, temp, a.window_s, a.deadband) if a.hysteresis else 0.0
        return k1 * (s * (b + ai) + h * br)

    def residual(x):
        return ys - model(x)

    # Start: every coefficient 0 but K1 = 1; tau the best of a log grid, by the SSR of a
    # polynomial least-squares fit (numpy.linalg.lstsq) at each grid value.
    def x_at(tau):
        x = np.zeros(n + 2 + m + (0 if device else 1) + (1 if a.hysteresis else 0))
        x[n + 1] = 1.0
        if not device:
            x[n + 2 + m] = tau / 1000.0
        return x

    x0 = x_at(600.0)
    if not device:
        taus = np.geomspace(a.tau_min, a.tau_max, 32)
        ssr = []
        for tau in taus:
            u = (lagged(t, case_c, tau) - a.t_ref) / scale
            design = np.column_stack([u**k for k in range(n + m + 1)] + [ai * u**k for k in range(m + 1)])
            ssr.append(np.sum((design @ np.linalg.lstsq(design, ys, rcond=None)[0] - ys) ** 2))
        x0 = x_at(taus[int(np.argmin(ssr))])
    fit = optimize.least_squares(residual, x0, jac="2-point", method="lm", x_scale="jac",
                                 xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000)
    x = fit.x

    def central_jacobian(x):  # of the residual, step 1e-6 relative
        jac = np.empty((len(ys), len(x)))
        for k in range(len(x)):
            hstep = 1e-6 * max(abs(x[k]), 1e-3)
            xp, xm = x.copy(), x.copy()
            xp[k] += hstep
            xm[k] -= hstep
            jac[:, k] = -(model(xp) - model(xm)) / (2.0 * hstep)
        return jac

    # Gauss-Newton polish: least_squares stops on its tolerances a little short of the minimum.
    for _ in range(4):
        jac = central_jacobian(x)
        x = x - np.linalg.lstsq(jac, residual(x), rcond=None)[0]
    r = residual(x)
    jac = central_jacobian(x)
    ssr = float(r @ r)
    dof = len(ys) - len(x)
    ainv = np.linalg.inv(jac.T @ jac)
    cov = ainv * ssr / dof
    # Temperature noise: W = dT/dc by lsim of unit readings, G = df/dT by central differences.
    beta, k1, sig, tau, h = unpack(x)
    temp = temperature(tau)
    if device:
        w = np.eye(len(t))
    else:  # column j = the lag's response to a unit reading at sample j (equal steps: shifts of j = 1)
        nn = len(t)
        w = np.zeros((nn, nn))
        w[:, 0] = lagged(t, np.eye(nn)[0], tau)
        one = lagged(t, np.eye(nn)[1], tau)
        for j in range(1, nn):
            w[j - 1 :, j] = one[: nn - j + 1]
    dtemp = 1e-4
    g = (model(x, temp + dtemp) - model(x, temp - dtemp)) / (2.0 * dtemp) if not a.hysteresis else None
    if a.hysteresis:  # the branch is held (taken as exact): difference the polynomial part only
        br = branch_of(t, temp, a.window_s, a.deadband)
        def poly_part(tt):
            u = (tt - a.t_ref) / scale
            b = np.polynomial.polynomial.polyval(u, beta)
            s = 1.0 + np.polynomial.polynomial.polyval(u, np.concatenate(([0.0], sig)))
            return k1 * s * (b + ai)
        g = (poly_part(temp + dtemp) - poly_part(temp - dtemp)) / (2.0 * dtemp)
    st2 = a.temp_noise_c**2
    gw = g[:, None] * w
    meat = jac.T @ gw @ gw.T @ jac
    s2 = (ssr - st2 * (np.trace(gw @ gw.T) - np.trace(ainv @ meat))) / dof
    cov_eiv = s2 * ainv + st2 * ainv @ meat @ ainv
    # Physical units.
    names = [f"b{k}" for k in range(n + 1)] + ["K1_ref"] + [f"s{k}" for k in range(1, m + 1)]
    factor = [scale**-k for k in range(n + 1)] + [k1s] + [scale**-k for k in range(1, m + 1)]
    if not device:
        names.append("tau")
        factor.append(1000.0)
    if a.hysteresis:
        names.append("h")
        factor.append(1.0)
    f = np.asarray(factor)
    grad = jac.T @ r
    out = {
        "names": names,
        "value": (x * f).tolist(),
        "sigma": (np.sqrt(np.diag(cov)) * np.abs(f)).tolist(),
        "sigma_eiv": (np.sqrt(np.diag(cov_eiv)) * np.abs(f)).tolist(),
        "ssr": ssr,
        "gradient_rel": float(np.max(np.abs(grad) / (np.sqrt(np.diag(jac.T @ jac)) * math.sqrt(ssr / dof)))),
        "status": int(fit.status),
        "nfev": int(fit.nfev),
    }
    with open(a.out, "w") as fh:
        json.dump(out, fh)


if __name__ == "__main__":
    main()
