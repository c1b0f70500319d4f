#!/usr/bin/python3
"""The speed yardstick: the full default study written the straightforward NumPy/SciPy way.

Boeren, Oomen, Steinbuch (ACC 2014), Sect. VI, with the defaults of docs/paper-setup.md and
config/paper.toml: 5 instruments (ls, m1, m2, prop, opt), m = 200 realizations, 10 updates each
(m2 spends two tasks per update), N = 6000 samples a task, one core. This is what a competent
engineer writes in an afternoon, not a tuned implementation: it is meant to run beside ffrig-study
so that the speed-up is a ratio measured in the same run (the machine is shared and noisy).
- A task's servo error is linear in theta (the plant is exactly in the model set): e = S P Psi r
  (theta0 - theta) - v, so the tasks of all realizations are one matrix product on S P Psi r,
  filtered once, and one draw of noise per task (ffrig-study's default superposed loop does the
  same). The noise comes from numpy's generator, not the rig's, so theta differs from
  ffrig-study's realization by realization; the statistics agree.
- Every filter that depends on a realization's theta (the regressor, prop's instrument) is one
  SciPy call per signal: sosfilt of (Cfb + Cff)^-1 in second-order sections, then lfilter of the
  FIR Psi (see psi_filtered); realizations and bootstrap steps are plain Python loops.
The first version (until this one) designed the sections with scipy.signal.zpk2sos, whose Python
pole pairing was two thirds of its 15 s; ~3x slower than the issue's plain NumPy/SciPy 4.5-5.9 s,
a slow yardstick that flattered the ratio. The sections now come from np.roots, conjugate pairs
side by side (sections below).

    /usr/bin/python3 bench/numpy_study.py            # full study, prints time and theta stats
    /usr/bin/python3 bench/numpy_study.py --check    # m = 20, 3 updates; exit 1 if biased
"""
import os

# One core: the yardstick is single-threaded by definition (set before numpy is imported).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from numpy.polynomial import polynomial as poly  # noqa: E402  (ascending powers = powers of q^-1)
from scipy.signal import lfilter, sosfilt  # noqa: E402

# ---- The paper's setup (Sect. VI); polynomials are coefficient arrays in powers of q^-1.
TS = 5e-4
PSI = [np.array([1.0, -2.0, 1.0]) / TS**2,                 # psi_a: acceleration
       np.array([1.0, -4.0, 6.0, -4.0, 1.0]) / TS**4]      # psi_s: snap
THETA0 = np.array([22.0, 3e-5])
THETA_INIT = np.array([16.0, 1e-5])
NC = np.array([0.0, 7.444e4, -1.47e5, 7.259e4])           # Cfb = NC / DC
DC = np.array([1.0, -2.736, 2.49, -0.7537])
LAMBDA = 2.5e-8
BOOTSTRAP_TOL, BOOTSTRAP_MAX = 1e-10, 30


def feedforward(theta):
    """F_theta = sum_i psi_i theta_i, the FIR polynomial of Cff(theta)."""
    return poly.polyadd(PSI[0] * theta[0], PSI[1] * theta[1])


# Exact plant P = NP / DP = 1 / (Psi theta0): theta0 is exactly in the model set.
NP, DP = np.array([1.0]), feedforward(THETA0)
A_CL = poly.polyadd(poly.polymul(DP, DC), poly.polymul(NP, NC))   # closed-loop characteristic


def check_stable(a, what):
    pole = np.abs(np.roots(a)).max()   # np.roots of the q^-1 coefficients gives the z-plane poles
    if not pole < 1.0:
        raise RuntimeError(f"{what} is unstable (pole magnitude {pole:.6g})")


def reference(n, ts, start=0.1, dwell=0.3, moves=(0.1, -0.1), p_init=0.0,
              v_max=0.5, a_max=10.0, j_max=1000.0):
    """3rd-order setpoint, exact samples of the piecewise-constant jerk (core/src/reference.cpp)."""
    segs = [[0.0, p_init, 0.0, 0.0, 0.0]]        # [t0, p0, v0, a0, jerk]

    def at(s, t):
        tau = t - s[0]
        return (s[1] + tau * (s[2] + tau * (s[3] / 2 + tau * s[4] / 6)),
                s[2] + tau * (s[3] + tau * s[4] / 2), s[3] + tau * s[4])

    t, p, first = start, p_init, True
    for d in moves:
        if d == 0.0:
            continue
        if not first:
            t += dwell
        first = False
        dist, sign = abs(d), np.sign(d)
        # Phase times of a symmetric move (Lambrechts et al. 2005): jerk, constant acc., cruise.
        tj = min(np.cbrt(dist / (2 * j_max)), np.sqrt(v_max / j_max), a_max / j_max)
        ta = max(0.0, min(v_max / (j_max * tj) - tj,
                          (-3 * tj + np.sqrt(tj * tj + 4 * dist / (j_max * tj))) / 2))
        v_peak = j_max * tj * (tj + ta)
        tv = max(0.0, (dist - v_peak * (2 * tj + ta)) / v_peak)
        segs.append([t, p, 0.0, 0.0, 0.0])
        for dur, jerk in zip((tj, ta, tj, tv, tj, ta, tj), (1, 0, -1, 0, -1, 0, 1)):
            if dur <= 0.0:
                continue
            segs[-1][4] = sign * j_max * jerk
            t += dur
            segs.append([t, *at(segs[-1], t), 0.0])
        segs[-1][1:4] = [p + d, 0.0, 0.0]        # end at rest exactly on target
        p += d
        t = segs[-1][0]
    if t > n * ts:
        raise ValueError(f"the reference ends at {t:.6g} s, after the task's {n * ts:.6g} s")
    tk = np.arange(n) * ts
    segs = np.array(segs)
    s = segs[np.searchsorted(segs[:, 0], tk, side="right") - 1]   # last segment with t0 <= t
    tau = tk - s[:, 0]
    return s[:, 1] + tau * (s[:, 2] + tau * (s[:, 3] / 2 + tau * s[:, 4] / 6))


def run_task(theta, r, rng):
    """One task with Cff(theta) simulated as one filter: e = S (1 - P Cff) r - eps, y = r - e
    (S H = 1, the stable form). study() uses the superposition instead; --check compares."""
    b_er = poly.polymul(DC, poly.polysub(DP, poly.polymul(NP, feedforward(theta))))
    e = lfilter(b_er, A_CL, r) - LAMBDA * rng.standard_normal(r.size)
    return e, r - e


def sections(b, a):
    """b / a (coefficients in powers of q^-1) as second-order sections for sosfilt, from the roots:
    complex poles with their conjugates, real ones two by two, zeros likewise (the missing ones
    at the origin), the gain in the first section. scipy.signal.zpk2sos gives the same filter,
    with a pairing that keeps each section's gain low; here in double precision with three
    sections that does not matter (the estimates agree to ~1e-12), and zpk2sos's pairing in
    Python cost 2/3 of this script's time."""
    poles, zeros = np.roots(a), _zeros(tuple(b))
    if not np.abs(poles).max() < 1.0:  # check it, do not assume it
        raise RuntimeError(f"unstable (pole magnitude {np.abs(poles).max():.6g})")
    n = (max(len(poles), len(zeros)) + 1) // 2
    den, num = _quadratics(poles, n), _quadratics(zeros, n)
    num[0] *= b[0] / a[0]
    return np.hstack([num, den])


@functools.lru_cache(maxsize=8)
def _zeros(b):
    """The roots of b, a tuple: the numerator Dc is the same in every update."""
    return np.roots(b)


def fir(psi, x):
    """The FIR filter psi (powers of q^-1) on x, from rest: lfilter(psi, [1], x), without
    lfilter's per-call set-up for a = [1] (np.apply_along_axis; half of lfilter's time here)."""
    return np.convolve(x, psi)[:len(x)]


def _quadratics(roots, n):
    """n monic quadratics [1, c1, c2] whose product has these roots (padded with roots at 0)."""
    upper = roots[roots.imag > 0]  # one of each conjugate pair
    real = np.sort(roots[roots.imag == 0].real)
    out = [[1.0, -2.0 * p.real, abs(p) ** 2] for p in upper]
    out += [[1.0, -(p + q), p * q] for p, q in zip(real[0::2], real[1::2])]
    if len(real) % 2:
        out.append([1.0, -real[-1], 0.0])
    out += [[1.0, 0.0, 0.0]] * (n - len(out))
    return np.array(out)


def psi_filtered(b, a, signals, form, what):
    """[Psi (b / a) x for x in signals], each an N x 2 matrix; b / a is (Cfb + Cff)^-1 for phi
    and prop, S P for opt. The filter is designed once and applied to every signal.

    form "lfilter": each column as ONE shift-form filter Psi_i b / a (docs/paper-setup.md's
    wording). In double
      precision its snap column is off by ~5e-4 relative: Psi_s has 1/Ts^4 ~ 1.6e13 coefficients
      whose products cancel in lfilter's state, next to poles at |z| ~ 0.99. The estimates stay
      sane, but that rounding jitters with theta at ~1e-6, so prop's bootstrap never gets below
      the 1e-10 tolerance and runs to the cap of 30 solves every update (the C++ settles in 3-4).
      (lfilter of b / a, then the FIR Psi, is ~4e-6 off: the bootstrap still runs to the cap.)
    form "sos" (default): b / a as one filter in second-order sections (sections, sosfilt), then
      the FIR Psi_i, as the C++ core does it (inverse_loop_filter, then basis_applied). ~1e-7
      relative, and the bootstrap settles in 3-5 solves like the C++."""
    if form == "lfilter":
        check_stable(a, what)
        return [np.column_stack([lfilter(poly.polymul(psi, b), a, x) for psi in PSI])
                for x in signals]
    try:
        sos = sections(b, a)
    except RuntimeError as e:
        raise RuntimeError(f"{what} is {e}") from None
    return [np.column_stack([fir(psi, g) for psi in PSI])
            for g in (sosfilt(sos, x) for x in signals)]


def psi_inverse_loop(theta, signals, form):
    """Psi (Cfb + Cff(theta))^-1 x for x in signals, with (Cfb + Cff)^-1 = Dc / (Nc + Dc F_theta)
    as one rational filter: inverting Nc/Dc + F piecewise cancels badly (poles next to z = 1)."""
    a = poly.polyadd(NC, poly.polymul(DC, feedforward(theta)))
    return psi_filtered(DC, a, signals, form, "(Cfb + Cff)^-1")


def solve_iv(z, phi, e):
    """theta_Delta = (Z^T Phi)^-1 Z^T e, columns scaled to unit RMS: theta_a ~ 22 and
    theta_s ~ 3e-5 make the raw columns differ by ~12 orders of magnitude. The scaling is applied
    to the 2 x 2 products (the same numbers as scaling the N x 2 columns first)."""
    sz = np.sqrt(np.einsum("ij,ij->j", z, z) / len(z))
    sp = np.sqrt(np.einsum("ij,ij->j", phi, phi) / len(phi))
    return np.linalg.solve((z.T @ phi) / np.outer(sz, sp), (z.T @ e) / sz) / sp


def study(method, m, updates, seed, r, form):
    """theta after the last update of each realization, and prop's solves per update."""
    psi_r = np.column_stack([fir(psi, r) for psi in PSI])                       # m1
    [z_opt] = psi_filtered(poly.polymul(NP, DC), A_CL, [r], form, "S P")       # opt: Psi S P r
    # e = S (1 - P Cff(theta)) r - v = S P Psi r (theta0 - theta) - v: P = 1 / (Psi theta0).
    sp_psi_r = z_opt.T.copy()                                                   # n_theta x N
    thetas = np.tile(THETA_INIT, (m, 1))
    solves, task = [], 0

    def noise():
        """lambda x white noise of task `task`, m x N: row `real` is realization real's, the same
        for every method."""
        nonlocal task
        task += 1
        return LAMBDA * np.random.default_rng([seed, task - 1]).standard_normal((m, r.size))

    def run_task_at(theta, v):
        """One task at theta with noise v: (e, y), y = r - e."""
        e = (THETA0 - theta) @ sp_psi_r - v
        return e, r - e

    for _ in range(updates):
        v_all = noise()
        if method == "m2":
            v2_all = noise()  # a second task with the same theta; its phi is the instrument
        for real in range(m):
            theta = thetas[real].copy()
            e, y = run_task_at(theta, v_all[real])
            if method == "prop":
                # Sect. V-B: instrument from r at theta, then at theta + theta_Delta, repeated
                # until theta_Delta settles (relative change <= tol; at most 30 solves in all).
                phi, z = psi_inverse_loop(theta, [y, r], form)
                delta, count = solve_iv(z, phi, e), 1
                while count < BOOTSTRAP_MAX:
                    [z] = psi_inverse_loop(theta + delta, [r], form)
                    new = solve_iv(z, phi, e)
                    count += 1
                    change = np.max(np.abs(new - delta) /
                                    np.maximum(np.abs(theta + new), 1e-300))
                    delta = new
                    if change <= BOOTSTRAP_TOL:
                        break
                solves.append(count)
            elif method == "m2":
                phi, z = psi_inverse_loop(theta, [y, run_task_at(theta, v2_all[real])[1]], form)
                delta = solve_iv(z, phi, e)
            else:
                [phi] = psi_inverse_loop(theta, [y], form)
                z = {"ls": phi, "m1": psi_r, "opt": z_opt}[method]
                delta = solve_iv(z, phi, e)
            thetas[real] = theta + delta  # the rig's update limits never bind here; left out
    return thetas, np.array(solves)


def superposition_error(r, tol=1e-4):
    """None if study()'s task, S P Psi r (theta0 - theta), matches the task filtered as one
    rational filter (run_task, noise-free) at theta_init; else what differs. The tolerance is
    the one filter's rounding (~4e-6 relative: its numerator carries Psi_s's 1/Ts^4)."""
    [sp_psi_r] = psi_filtered(poly.polymul(NP, DC), A_CL, [r], "sos", "S P")
    e_sum = (THETA0 - THETA_INIT) @ sp_psi_r.T
    e_one, _ = run_task(THETA_INIT, r, np.random.default_rng(0))
    e_one += LAMBDA * np.random.default_rng(0).standard_normal(r.size)  # the same draw back out
    err = np.abs(e_sum - e_one).max() / np.abs(e_one).max()
    return None if err < tol else f"superposed task differs from run_task by {err:.3g} relative"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--realizations", type=int, default=200)
    ap.add_argument("--updates", type=int, default=10)
    ap.add_argument("--samples", type=int, default=6000)
    ap.add_argument("--methods", default="ls,m1,m2,prop,opt")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--filter", choices=("sos", "lfilter"), default="sos",
                    help="how Psi (Cfb + Cff)^-1 is filtered (see psi_filtered): sos (default, "
                         "accurate) or lfilter (one shift-form filter; prop's bootstrap then "
                         "never settles and always runs 30 solves)")
    ap.add_argument("--json", metavar="FILE",
                    help="write the run's wall and CPU seconds here as JSON (the benches read it)")
    ap.add_argument("--check", action="store_true",
                    help="sanity test: m = 20, 3 updates; exit 1 unless the m1/prop/opt means "
                         "are within 5 standard errors (std / sqrt(m)) of theta0")
    args = ap.parse_args()
    if args.check:
        args.realizations, args.updates = 20, 3
    methods = args.methods.split(",")
    for mth in methods:
        if mth not in ("ls", "m1", "m2", "prop", "opt"):
            ap.error(f"unknown method {mth!r} (ls, m1, m2, prop, opt)")

    check_stable(A_CL, "the closed loop")   # check it, do not assume it (docs/paper-setup.md)
    r = reference(args.samples, TS)
    if args.check:
        failed_superposition = superposition_error(r)
    t0, c0 = time.perf_counter(), time.process_time()
    results = {mth: study(mth, args.realizations, args.updates, args.seed, r, args.filter)
               for mth in methods}
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0

    print(f"numpy-study: theta after the last update, mean +- std over {args.realizations} "
          f"realizations (filter {args.filter})")
    failed = []
    for mth, (th, solves) in results.items():
        mean, std = th.mean(axis=0), th.std(axis=0, ddof=1)
        bias = (mean - THETA0) / THETA0
        print(f"{mth:5s} theta_a {mean[0]:.9g} +- {std[0]:.3g}   theta_s {mean[1]:.7g} +- "
              f"{std[1]:.3g}   relative bias [{bias[0]:+.2g}, {bias[1]:+.2g}]")
        if solves.size:
            print(f"      bootstrap: {solves.mean():.2f} solves per update (max {solves.max()}), "
                  f"{np.count_nonzero(solves >= BOOTSTRAP_MAX)} of {solves.size} updates at "
                  f"the cap of {BOOTSTRAP_MAX}")
        stderr = std / np.sqrt(len(th))
        if mth in ("m1", "prop", "opt") and np.any(np.abs(mean - THETA0) > 5 * stderr):
            failed.append(mth)
    print(f"numpy-study: {seconds:.3f} s for {','.join(methods)} m={args.realizations} "
          f"updates={args.updates} N={args.samples} ({cpu:.3f} s CPU)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"seconds": seconds, "cpu_seconds": cpu, "methods": methods,
                       "realizations": args.realizations, "updates": args.updates,
                       "samples": args.samples}, f)
    if args.check and failed_superposition:
        print(f"numpy-study: check FAILED: {failed_superposition}", file=sys.stderr)
        return 1
    if args.check and failed:
        print(f"numpy-study: check FAILED: mean theta of {', '.join(failed)} is more than 5 "
              f"standard errors from theta0 = {THETA0.tolist()}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
