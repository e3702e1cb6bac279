#!/usr/bin/python3
"""Regenerates the IAU 1980 nutation series table of core/sky/src/precession.cpp.

The 106 terms of the IAU 1980 theory (Seidelmann 1982; Explanatory Supplement 1992 table 3.222.1)
are recovered here by least squares from ERFA's eraNut80 (python3-erfa, an oracle only): the
argument multipliers are searched among the 678 luni-solar arguments of IAU 2000A (Skyfield's
nals_t), the fundamental arguments are the IAU 1980 ones, and dpsi = sum (A + B T) sin(arg),
deps = sum (C + D T) cos(arg) in units of 0.0001 arcsec. The fit residual is ~1e-8 units and
exactly 106 non-zero terms come out; printed rounded (A, C to 1 unit, B, D to 0.1 unit) as C++
rows {l, l', F, D, Om, A, B, C, D}. tests/core/sky/test_precession.cpp then checks the C++ series
against ERFA to 1e-12 rad. Run with /usr/bin/python3 (needs python3-erfa, python3-skyfield).
"""
import numpy as np
import erfa
from skyfield.nutationlib import nals_t

AS = np.pi / 180 / 3600
REV = 1296000.0


def arguments(t):
    l = (485866.733 + (1325 * REV + 715922.633) * t + 31.310 * t**2 + 0.064 * t**3) * AS
    lp = (1287099.804 + (99 * REV + 1292581.224) * t - 0.577 * t**2 - 0.012 * t**3) * AS
    f = (335778.877 + (1342 * REV + 295263.137) * t - 13.257 * t**2 + 0.011 * t**3) * AS
    d = (1072261.307 + (1236 * REV + 1105601.328) * t - 6.891 * t**2 + 0.019 * t**3) * AS
    om = (450160.280 - (5 * REV + 482890.539) * t + 7.455 * t**2 + 0.008 * t**3) * AS
    return np.stack([l, lp, f, d, om], axis=1)


def main():
    # Unique multiplier rows up to sign (sin is odd, cos even).
    rows = {}
    for m in nals_t:
        m = tuple(int(x) for x in m)
        nz = [x for x in m if x != 0]
        if nz and nz[0] < 0:
            m = tuple(-x for x in m)
        rows[m] = True
    mult = np.array(list(rows), dtype=float)
    t = np.linspace(-3, 3, 9000)
    dpsi, deps = erfa.nut80(np.full_like(t, 2451545.0), t * 36525.0)
    dpsi /= AS * 1e-4
    deps /= AS * 1e-4
    arg = arguments(t) @ mult.T
    s, c = np.sin(arg), np.cos(arg)
    cp = np.linalg.lstsq(np.hstack([s, s * t[:, None]]), dpsi, rcond=None)[0]
    ce = np.linalg.lstsq(np.hstack([c, c * t[:, None]]), deps, rcond=None)[0]
    n = len(mult)
    out = []
    for i in range(n):
        a, b, cc, d = round(cp[i]), round(cp[n + i], 1), round(ce[i]), round(ce[n + i], 1)
        if a or b or cc or d:
            out.append((mult[i].astype(int), a, b, cc, d))
    out.sort(key=lambda r: -abs(r[1]))
    assert len(out) == 106, len(out)
    for m, a, b, cc, d in out:
        print("    {{{:2d}, {:2d}, {:2d}, {:2d}, {:2d}, {:9.1f}, {:6.1f}, {:8.1f}, {:5.1f}}},".format(
            *m, float(a), b + 0.0, float(cc), d + 0.0))


if __name__ == "__main__":
    main()
