#!/usr/bin/python3
"""numpy/scipy pipeline fitting the same model as fit_bench's ceres_lag_free case, tau fitted.

Model (docs/fit-json.md, no hysteresis, d = T - T_ref):
    output = K1_ref*(1 + sum_k s_k d^k) * (sum_k b_k d^k + a_i),   T = case temperature lagged by tau
with the lag discretised exactly for a case temperature linear between samples (fit/include/ats/fit/
lag.hpp): T_i = alpha*T_{i-1} + (1 - beta)*c_i + (beta - alpha)*c_{i-1}, alpha = exp(-h/tau),
beta = (tau/h)(1 - alpha), T_0 = c_0.

Written the way a careful numpy user would, vectorised throughout:
  * the lag and its derivative in tau are IIR filters (scipy.signal.lfilter) when the sampling
    step is constant (as in the bench data), a Python loop otherwise;
  * start: scipy.optimize.minimize_scalar (bounded, on ln tau) of the SSR of the linear relaxation
    (numpy.linalg.lstsq on Legendre features u^0..u^(n+m), a_i*u^0..u^m), the polynomial
    coefficients from numpy.polyfit per orientation;
  * fit: scipy.optimize.least_squares (method 'lm', analytic Jacobian, all 1 M residuals) of every
    coefficient and tau, tolerances 1e-12;
  * sigma: (J'J)^-1 * SSR/(N - p).

Input FILE: float64 little-endian records (time_s, output, input_g, case_temp_c). Arguments:
FILE T_REF_C BIAS_ORDER SF_ORDER TAU_MIN_S TAU_MAX_S. Prints one line of key=value pairs:
wall and CPU seconds (cpu_s: this process), tau, its sigma, b0, K1_ref, iterations.
"""
import math
import sys
import time

import numpy as np
from numpy.polynomial import legendre
from scipy import optimize, signal


def lag_steps(t_s, tau_s):
    h = np.diff(t_s)
    alpha = np.exp(-h / tau_s)
    beta = tau_s / h * (1.0 - alpha)
    return h, alpha, beta


def lag(t_s, case_c, tau_s):
    """T and dT/dtau (exact first-order hold)."""
    h, alpha, beta = lag_steps(t_s, tau_s)
    uniform = np.allclose(h, h[0], rtol=1e-9, atol=0.0)
    dc = np.diff(case_c)
    if uniform:
        a, b = alpha[0], beta[0]
        temp = signal.lfilter([1.0 - b, b - a], [1.0, -a], case_c, zi=[case_c[0] * b])[0]
    else:
        temp = np.empty_like(case_c)
        temp[0] = case_c[0]
        tl, cl, al, bl = temp.tolist(), case_c.tolist(), alpha.tolist(), beta.tolist()
        for i in range(1, len(cl)):
            tl[i] = cl[i] + (tl[i - 1] - cl[i - 1]) * al[i - 1] - (cl[i] - cl[i - 1]) * bl[i - 1]
        temp = np.asarray(tl)
    # dT_i/dtau = alpha*dT_{i-1}/dtau + (T_{i-1} - c_{i-1})*dalpha - dc*dbeta
    dalpha = alpha * h / tau_s**2
    dbeta = (1.0 - alpha) / h - alpha / tau_s
    drive = np.concatenate(([0.0], (temp[:-1] - case_c[:-1]) * dalpha - dc * dbeta))
    if uniform:
        dtemp = signal.lfilter([1.0], [1.0, -alpha[0]], drive)
    else:
        dl, al, dr = [0.0] * len(drive), alpha.tolist(), drive.tolist()
        for i in range(1, len(dr)):
            dl[i] = al[i - 1] * dl[i - 1] + dr[i]
        dtemp = np.asarray(dl)
    return temp, dtemp


def main():
    path = sys.argv[1]
    t_ref, n, m = float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    tau_lo, tau_hi = float(sys.argv[5]), float(sys.argv[6])
    wall0, cpu0 = time.perf_counter(), time.process_time()
    data = np.fromfile(path, dtype="<f8").reshape(-1, 4)
    t_s, out, ai, case_c = (np.ascontiguousarray(data[:, k]) for k in range(4))
    scale = max(np.max(np.abs(case_c - t_ref)), 1e-6)

    def relaxed_ssr(log_tau):
        temp, _ = lag(t_s, case_c, math.exp(log_tau))
        u = (temp - t_ref) / scale
        lv = legendre.legvander(u, n + m)
        design = np.hstack([lv, ai[:, None] * lv[:, : m + 1]])
        _, res, _, _ = np.linalg.lstsq(design, out, rcond=None)
        return float(res[0]) if res.size else float(np.sum((design @ np.linalg.lstsq(design, out, rcond=None)[0] - out) ** 2))

    scan = optimize.minimize_scalar(relaxed_ssr, bounds=(math.log(tau_lo), math.log(tau_hi)), method="bounded",
                                    options={"xatol": 1e-4})
    tau0 = math.exp(scan.x)
    temp0, _ = lag(t_s, case_c, tau0)
    d0 = temp0 - t_ref
    up, dn = ai > 0.0, ai < 0.0
    p_up, p_dn = np.polyfit(d0[up], out[up], n + m), np.polyfit(d0[dn], out[dn], n + m)
    q = np.polysub(p_up, p_dn) / 2.0  # K1(d)
    k1 = np.polyval(q, 0.0)
    s0 = [np.polyder(q, k)[-1] / math.factorial(k) / k1 for k in range(1, m + 1)]  # Taylor at d = 0
    grid = np.linspace(d0.min(), d0.max(), 200)
    bias_grid = (np.polyval(p_up, grid) + np.polyval(p_dn, grid)) / 2.0 / np.polyval(q, grid)
    b0 = np.polyfit(grid, bias_grid, n)[::-1]
    # x = [b_0..b_n, K1_ref, s_1..s_m, tau], in scaled units (b_k*scale^k, s_k*scale^k).
    x0 = np.concatenate([b0 * scale ** np.arange(n + 1), [k1], np.asarray(s0) * scale ** np.arange(1, m + 1), [tau0]])

    def model(x):
        temp, dtemp = lag(t_s, case_c, x[-1])
        u = (temp - t_ref) / scale
        b = np.polynomial.polynomial.polyval(u, x[: n + 1])
        db = np.polynomial.polynomial.polyval(u, x[1 : n + 1] * np.arange(1, n + 1)) if n > 0 else 0.0 * u
        sc = np.concatenate([[0.0], x[n + 2 : n + 2 + m]])
        s = 1.0 + np.polynomial.polynomial.polyval(u, sc)
        ds = np.polynomial.polynomial.polyval(u, sc[1:] * np.arange(1, m + 1)) if m > 0 else 0.0 * u
        return u, b, db, s, ds, temp, dtemp

    def residual(x):
        u, b, db, s, ds, _, _ = model(x)
        return out - x[n + 1] * s * (b + ai)

    def jacobian(x):
        u, b, db, s, ds, _, dtemp = model(x)
        k1x = x[n + 1]
        acc = b + ai
        cols = [k1x * s * u**k for k in range(n + 1)] + [s * acc] + [k1x * u**k * acc for k in range(1, m + 1)]
        cols.append(k1x * (ds * acc + s * db) / scale * dtemp)
        return -np.column_stack(cols)

    fit = optimize.least_squares(residual, x0, jac=jacobian, method="lm", x_scale="jac",
                                 ftol=1e-12, xtol=1e-12, gtol=1e-12)
    jac = fit.jac
    dof = len(out) - len(fit.x)
    cov = np.linalg.inv(jac.T @ jac) * (2.0 * fit.cost / dof)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    print(f"wall_s={wall:.4f} cpu_s={cpu:.4f} tau_s={fit.x[-1]:.9f} tau_sigma_s={math.sqrt(cov[-1, -1]):.6g} "
          f"b0_g={fit.x[0]:.12e} k1_ref={fit.x[n + 1]:.12f} nfev={fit.nfev} status={fit.status} scan_tau_s={tau0:.4f}")


if __name__ == "__main__":
    main()
