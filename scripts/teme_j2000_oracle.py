#!/usr/bin/python3
"""Oracle for tests/core/sky/test_precession.cpp: the TEME -> J2000 rotation at given UTC instants.

Usage: teme_j2000_oracle.py UNIX_US...   For each instant one line of 18 numbers: the matrix M
(row-major, r_j2000 = M r_teme) from ERFA's IAU 1976/1980 routines (pmat76, nut80, obl80,
numat; eqe = dpsi cos(eps) as TEME defines it), then Skyfield's TEME -> GCRS matrix (IAU
2000A/2006 with frame bias). Needs Debian's python3-erfa and python3-skyfield.
"""
import sys
import numpy as np
import erfa
from skyfield.api import load
from skyfield.sgp4lib import TEME


def erfa_matrix(unix_us):
    days, rem = divmod(unix_us, 86400 * 10**6)
    u1, u2 = 2440587.5 + days, rem / 86400e6
    a1, a2 = erfa.utctai(u1, u2)
    t1, t2 = erfa.taitt(a1, a2)
    p = erfa.pmat76(t1, t2)
    dpsi, deps = erfa.nut80(t1, t2)
    eps = erfa.obl80(t1, t2)
    n = erfa.numat(eps, dpsi, deps)
    tod_from_teme = erfa.rz(-dpsi * np.cos(eps), np.eye(3))
    return p.T @ n.T @ tod_from_teme


def skyfield_matrix(ts, unix_us):
    days, rem = divmod(unix_us, 86400 * 10**6)
    t = ts.utc(1970, 1, 1 + days, 0, 0, rem / 1e6)
    return TEME.rotation_at(t).T


def main():
    ts = load.timescale(builtin=True)
    for a in sys.argv[1:]:
        us = int(a)
        m1 = erfa_matrix(us)
        m2 = skyfield_matrix(ts, us)
        print(" ".join("%.17g" % x for x in list(m1.ravel()) + list(m2.ravel())))


if __name__ == "__main__":
    main()
