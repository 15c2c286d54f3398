#!/usr/bin/env python3
"""A point mass hitting a linear penalty spring, integrated by the central difference (leapfrog)
as riverblock integrates its blocks: v(n+1/2) = v(n-1/2) + dt F(x_n)/m, x(n+1) = x(n) + dt v(n+1/2),
F = k d for a penetration d > 0 (optionally with a dashpot on v(n-1/2)).

The contact is found at a depth between 0 and |v| dt: its phase theta in [0, 1). The exact,
undamped impact returns v_out = -v_in. The discrete one does not; this prints, for a range of
omega_c dt (omega_c = sqrt(k/m)), the mean and spread of v_out^2 / v_in^2 over the phases:
the energy an undamped penalty impact gains or loses. docs/contact.md, "Session 14".

A second table (session 15, docs/contact.md "Session 15") does the same with a softened onset:
F = k d^2 / (2 d_s) below d_s and k (d - d_s / 2) beyond, d_s = kappa |v_in| dt, so that the
stiffness rises continuously from 0 to k. In this model it removes most of the error; in the
1000-block avalanche it did not (docs/contact.md).

Run: python3 validation/penalty_impact/penalty_impact_1d.py
"""
import math


def impact(w_dt, theta, zeta=0.0, kappa=0.0):
    k = m = 1.0
    dt = w_dt / math.sqrt(k / m)
    c = 2.0 * zeta * math.sqrt(k * m)
    v = -1.0                 # v(n - 1/2), towards the wall at x = 0
    x = theta * dt           # x(n): theta of one step's travel above the wall
    ds = kappa * abs(v) * dt
    for it in range(100000):
        d = -x
        if d > 0:
            fs = k * (d * d / (2 * ds) if d < ds else d - 0.5 * ds)
            f = fs - c * v
        else:
            f = 0.0
        v += dt * f / m
        x += dt * v
        if x > 0 and v > 0 and it > 2:
            return v
    return v


def table(kappa, n):
    label = "linear onset" if kappa == 0 else "softened onset, d_s = %g |v| dt" % kappa
    print("%s\nomega_c dt | mean v_out^2/v_in^2 | std   | min   | max     (undamped, %d phases)" % (label, n))
    for w_dt in (1.8, 1.4, 1.12, 0.9, 0.6, 0.4, 0.2):
        e = [impact(w_dt, (q + 0.5) / n, kappa=kappa) ** 2 for q in range(n)]
        mean = sum(e) / n
        std = math.sqrt(sum((x - mean) ** 2 for x in e) / n)
        print("%10.2f | %19.5f | %.4f | %.4f | %.4f" % (w_dt, mean, std, min(e), max(e)))


def main():
    n = 4000
    for kappa in (0.0, 1.0, 2.0):
        table(kappa, n)


if __name__ == "__main__":
    main()
