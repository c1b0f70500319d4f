#!/usr/bin/env python3
"""The [plant] num/den (in q^-1) of a two-mass stage driven and measured at the motor.

P(s) = (m2 s^2 + d s + k) / (s^2 [m1 m2 s^2 + (m1 + m2)(d s + k)]), discretised with the
backward difference s = (1 - q^-1) / Ts (the one the [basis] `difference` entries use, so a
rational basis over the same differences holds P^-1 exactly). k and d follow from the
anti-resonance f_ar (k = m2 (2 pi f_ar)^2) and its damping ratio zeta (d = 2 zeta sqrt(k m2)).
Prints the TOML lines and the rational theta0. In s: numerator [a, j, s] = [(m1 + m2),
(m1 + m2) d / k, m1 m2 / k] over the denominator 1 + (d / k) s + (m2 / k) s^2. The [basis]
denominator entries d1, d2 (`difference = n`) are the differences without their constant term,
phi_n = ((1 - q^-1)^n - 1) / Ts^n, so that A(theta) = 1 + sum_n phi_n theta_a,n is monic: the
same Cff is theta_b = b / c0, theta_a = a / c0 with c0 = 1 + sum_n a_n / Ts^n.

  examples/two_mass/two_mass_plant.py --m1 12 --m2 10 --f-ar 60 --zeta 0.02 --ts 5e-4
"""
import argparse
import math


def mul(a, b):
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def add(*ps):
    n = max(len(p) for p in ps)
    return [sum(p[i] if i < len(p) else 0.0 for p in ps) for i in range(n)]


def scale(p, c):
    return [c * x for x in p]


def two_mass(m1, m2, f_ar, zeta, ts):
    w_ar = 2.0 * math.pi * f_ar
    k = m2 * w_ar**2
    d = 2.0 * zeta * math.sqrt(k * m2)
    x = [1.0, -1.0]  # 1 - q^-1 = Ts s
    x2 = mul(x, x)
    # Multiplied through by Ts^4: num = Ts^2 (m2 x^2 + d Ts x + k Ts^2),
    # den = x^2 (m1 m2 x^2 + (m1 + m2) d Ts x + (m1 + m2) k Ts^2); den[0] = m1 m2, scaled to 1.
    num = scale(add(scale(x2, m2), scale(x, d * ts), [k * ts * ts]), ts * ts)
    inner = add(scale(x2, m1 * m2), scale(x, (m1 + m2) * d * ts), [(m1 + m2) * k * ts * ts])
    den = mul(x2, inner)
    num = scale(num, 1.0 / den[0])
    den = scale(den, 1.0 / den[0])
    f_r = f_ar * math.sqrt((m1 + m2) / m1)
    return {"k": k, "d": d, "f_r": f_r, "num": num, "den": den,
            "theta_b": [m1 + m2, (m1 + m2) * d / k, m1 * m2 / k],
            "theta_a": [d / k, m2 / k],
            "c0": 1.0 + d / k / ts + m2 / k / ts**2}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--m1", type=float, required=True, help="motor mass [kg]")
    p.add_argument("--m2", type=float, required=True, help="load mass [kg]")
    p.add_argument("--f-ar", type=float, required=True, help="anti-resonance [Hz]")
    p.add_argument("--zeta", type=float, default=0.02, help="damping ratio of the anti-resonance")
    p.add_argument("--ts", type=float, required=True, help="sample time [s]")
    a = p.parse_args()
    s = two_mass(a.m1, a.m2, a.f_ar, a.zeta, a.ts)
    print(f"# m1 = {a.m1:g} kg, m2 = {a.m2:g} kg, k = {s['k']:.6g} N/m, d = {s['d']:.6g} N s/m:"
          f" anti-resonance {a.f_ar:g} Hz, resonance {s['f_r']:.4g} Hz, Ts = {a.ts:g} s")
    print("num = [" + ", ".join(repr(v) for v in s["num"]) + "]")
    print("den = [" + ", ".join(repr(v) for v in s["den"]) + "]")
    print("# in s: numerator (a, j, s) = [" + ", ".join(f"{v:.9g}" for v in s["theta_b"]) +
          "], denominator (s, s^2) = [" + ", ".join(f"{v:.9g}" for v in s["theta_a"]) + "]")
    c0 = s["c0"]
    theta0 = [v / c0 for v in s["theta_b"] + s["theta_a"]]
    print(f"# [basis] denominator d1, d2 (monic A, c0 = {c0:.9g}):")
    print("theta0 = [" + ", ".join(repr(v) for v in theta0) + "]")


if __name__ == "__main__":
    main()
