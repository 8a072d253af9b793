#!/usr/bin/python3
"""numpy.polyfit pipeline on the fit_bench data, for comparison with the Ceres fit.

Input FILE: float64 little-endian records (time_s, output_ma, input_g, case_temp_c), then
the script's own settings on the command line: FILE TAU_S T_REF_C ORDER.
Pipeline: exact first-order lag of the case temperature (Python loop, same recursion as
fit/src/lag.cpp), then per orientation (a_i = +1 g, -1 g) numpy.polyfit of output against
d = T - T_ref (ORDER), then K1(d) = (P+ - P-)/2, K0(d) = (P+ + P-)/(2 K1(d)) at d = 0.
Prints one line: key=value pairs (seconds and the coefficients at T_ref).
"""
import math
import sys
import time

import numpy as np


def main():
    path, tau_s, t_ref_c, order = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    t0 = time.perf_counter()
    data = np.fromfile(path, dtype="<f8").reshape(-1, 4)
    t_s, out, ai, case_c = data[:, 0], data[:, 1], data[:, 2], data[:, 3]
    t1 = time.perf_counter()
    temp = np.empty_like(case_c)
    temp[0] = case_c[0]
    tl, cl = t_s.tolist(), case_c.tolist()
    prev = cl[0]
    res = [prev]
    for i in range(1, len(tl)):
        h = tl[i] - tl[i - 1]
        if h <= 0.0:
            prev = cl[i]
        else:
            a = math.exp(-h / tau_s)
            prev = cl[i] + (prev - cl[i - 1]) * a - (cl[i] - cl[i - 1]) * (tau_s / h) * (1.0 - a)
        res.append(prev)
    temp = np.asarray(res)
    t2 = time.perf_counter()
    d = temp - t_ref_c
    up, dn = ai > 0.5, ai < -0.5
    p_up = np.polyfit(d[up], out[up], order)
    p_dn = np.polyfit(d[dn], out[dn], order)
    k1 = (np.polyval(p_up, 0.0) - np.polyval(p_dn, 0.0)) / 2.0
    k0 = (np.polyval(p_up, 0.0) + np.polyval(p_dn, 0.0)) / 2.0 / k1
    t3 = time.perf_counter()
    print(f"load_s={t1 - t0:.4f} lag_s={t2 - t1:.4f} polyfit_s={t3 - t2:.4f} total_s={t3 - t0:.4f} "
          f"k1_ref={k1:.9f} b0_g={k0:.9e}")


if __name__ == "__main__":
    main()
