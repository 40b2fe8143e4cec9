#!/usr/bin/python3
"""Point-mass lower bound and estimate of the race time of a course (default: the AlphaPilot final course).

Course (--course FILE, config/courses/): start at rest at its start position, then every race gate
centre (mean of the 4 nominal corners) in race order, every lap. Lap = time at the
last gate centre. Vehicle: point mass, thrust acceleration |f| <= F = Tmax/m = 36.98 m/s^2,
a = f - g z - c |v| v with c = 0.1 1/m (drag), g = 9.81 m/s^2. No other limit (no rate, no
attitude, no v_max, no motor lag).

1. LOWER BOUND (valid for every trajectory of this point mass through the centres in order):
   - Any path through the points in order is at least as long as the polyline: L = sum of the
     straight segments start -> gate 1 -> ... -> gate 11.
   - The speed gains at most d|v|/dt = v_hat . a = v_hat . f - g v_hat_z - c |v|^2 <= (F + g) - c |v|^2
     (thrust fully along the velocity, gravity helping at most g when diving). Along arc length s:
     d(v^2)/ds <= 2 (A - c v^2), A = F + g = 46.79, so v(s) <= v_max(s) = sqrt(A/c (1 - exp(-2 c s))).
   - Hence t >= integral_0^L ds / v_max(s): no braking, no turns, any speed at the gates, drag kept
     only where it provably slows (it always opposes the speed). Printed also without drag (c = 0:
     v = sqrt(2 A s)), which is weaker still.
   This bound assumes the drone must pass exactly through each centre; passing anywhere in an
   opening (0.75 m-ish of slack per gate) could shorten L by a few metres: the bound printed with
   --slack uses L minus 2*slack per gate (a valid bound for that looser rule, by the triangle inequality).

2. ESTIMATE (tighter, not a strict bound): a 1-D forward/backward speed-profile pass along a
   smoothed polyline. Each interior corner of turn angle theta is replaced by a circular fillet in
   the plane of its two segments, of the largest radius R that (a) passes within `--corner-tol`
   (default 0.5 m: gate half openings are >= 0.9 m, minus the 0.15 m collision sphere and margin) of
   the gate centre, R = tol / (1/cos(theta/2) - 1), and (b) fits in half of each adjacent segment.
   Acceleration budget: a_lim = sqrt(F^2 - g^2) = 35.65 m/s^2 (thrust with its vertical part
   holding the weight, i.e. level flight) shared as a friction circle between the centripetal
   v^2/R and the tangential part; drag -c v^2 slows the forward pass and helps the backward
   (braking) pass. Speed on an arc <= sqrt(a_lim R). Start at rest, free end speed.
"""
import argparse
import math
import os

import course_file

F = 36.98  # m/s^2, Tmax / m (--thrust sets another)
G = 9.81
C = 0.1  # 1/m, drag coefficient: a_drag = -C |v| v


def load_course(data, path=""):
    _, start, order, gates, _ = course_file.load(path, data)
    return order, [tuple(start)] + [course_file.center(gates[n]) for n in order]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def norm(a):
    return math.sqrt(sum(x * x for x in a))


def time_from_rest(L, A, c, n=200000):
    """integral_0^L ds / v(s), v(s)^2 = A/c (1 - exp(-2 c s)) (c = 0: 2 A s); midpoint rule, the
    1/sqrt(s) singularity at s = 0 handled exactly on the first cell (v^2 ~ 2 A s there)."""
    ds = L / n
    t = 2.0 * math.sqrt(ds / (2.0 * A))  # exact for v = sqrt(2 A s) on [0, ds]
    for k in range(1, n):
        s = (k + 0.5) * ds
        v2 = 2.0 * A * s if c == 0 else A / c * (1.0 - math.exp(-2.0 * c * s))
        t += ds / math.sqrt(v2)
    return t


def speed_profile_estimate(pts, corner_tol, ds=0.005):
    a_lim = math.sqrt(F * F - G * G)
    seg = [norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1)]
    # Per interior vertex: fillet radius and the length it removes from each adjacent segment.
    R, cut, arc = {}, {}, {}
    for i in range(1, len(pts) - 1):
        u = sub(pts[i], pts[i - 1])
        w = sub(pts[i + 1], pts[i])
        cosang = sum(u[k] * w[k] for k in range(3)) / (norm(u) * norm(w))
        theta = math.acos(max(-1.0, min(1.0, cosang)))  # turn angle
        if theta < 1e-6:
            continue
        r = corner_tol / (1.0 / math.cos(theta / 2.0) - 1.0) if theta < math.pi - 1e-6 else 0.0
        r = min(r, 0.5 * min(seg[i - 1], seg[i]) / math.tan(theta / 2.0))
        R[i], cut[i], arc[i] = r, r * math.tan(theta / 2.0), r * theta
    # Arc-length curvature profile: straight pieces and arcs.
    pieces = []  # (length, radius or inf)
    for i in range(len(seg)):
        L = seg[i] - cut.get(i, 0.0) - cut.get(i + 1, 0.0)
        pieces.append((L, math.inf))
        if i + 1 in R:
            pieces.append((arc[i + 1], R[i + 1]))
    radius = []
    for L, r in pieces:
        n = max(1, int(round(L / ds)))
        radius += [r] * n
    n = len(radius)
    step = sum(L for L, _ in pieces) / n
    vcap = [math.sqrt(a_lim * r) if r < math.inf else math.inf for r in radius]

    def tangential(v, r):
        if r <= 0.0:  # a reversal (turn of 180 deg at the point): the point mass stops there
            return a_lim if v == 0.0 else 0.0
        lat = v * v / r if r < math.inf else 0.0
        return math.sqrt(max(0.0, a_lim * a_lim - lat * lat))

    # Backward pass (braking, drag helps): v_b[k] = max speed at node k so the rest is feasible.
    vb = [math.inf] * (n + 1)
    for k in range(n - 1, -1, -1):
        v = min(vb[k + 1], vcap[k])
        if v < math.inf:
            v2 = v * v + 2.0 * step * (tangential(v, radius[k]) + C * v * v)
            vb[k] = min(math.sqrt(v2), vcap[k])
        else:
            vb[k] = vcap[k]
    # Forward pass from rest (drag slows).
    v = [0.0] * (n + 1)
    t = 0.0
    for k in range(n):
        r = radius[k]
        vk = v[k]
        v2 = vk * vk + 2.0 * step * (tangential(vk, r) - C * vk * vk)
        v[k + 1] = min(math.sqrt(max(v2, 0.0)), vcap[k], vb[k + 1])
        vm = 0.5 * (vk + v[k + 1])
        t += step / vm if vm > 1e-9 else math.sqrt(2.0 * step / a_lim)
    return t, max(v), R


def main():
    global F
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--course", default="", help="course file (default: config/courses/alphapilot_final.yaml)")
    ap.add_argument("--data", default="", help="AlphaPilot data folder (default: $DR_ALPHAPILOT_DATA or ../shared/alphapilot)")
    ap.add_argument("--corner-tol", type=float, default=0.5, help="m, estimate: fillet distance from a gate centre")
    ap.add_argument("--slack", type=float, default=0.75, help="m, per-gate slack for the looser bound")
    ap.add_argument("--thrust", type=float, default=F,
                    help="m/s^2, the thrust limit T/m (default %.2f, the airframe's; a profile's thrust_accel_max "
                         "gives the estimate at the limit its plans keep)" % F)
    args = ap.parse_args()
    if not 10.0 < args.thrust < 1000.0:
        ap.error("--thrust %g: not within (10, 1000) m/s^2 (it must hold the weight, 9.81)" % args.thrust)
    F = args.thrust
    names, pts = load_course(args.data, args.course)
    L = sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))
    A = F + G
    print("course: start -> %s, polyline length %.2f m" % (" -> ".join(names), L))
    t_drag = time_from_rest(L, A, C)
    t_nodrag = time_from_rest(L, A, 0.0)
    print("lower bound (|dv/dt| <= F + g - c v^2, straight polyline, from rest): %.3f s" % t_drag)
    print("  same without drag (weaker): %.3f s; top speed of the bound %.2f m/s" % (t_nodrag, math.sqrt(A / C)))
    Ls = max(0.0, L - 2.0 * args.slack * len(names))
    print("  looser rule (anywhere within %.2f m of each centre, L >= %.2f m): %.3f s"
          % (args.slack, Ls, time_from_rest(Ls, A, C)))
    t_est, vmax, R = speed_profile_estimate(pts, args.corner_tol)
    print("estimate (friction circle a_lim = sqrt(F^2 - g^2) = %.2f, drag, fillets within %.2f m of centres): "
          "%.3f s, top speed %.2f m/s" % (math.sqrt(F * F - G * G), args.corner_tol, t_est, vmax))
    print("  fillet radii (m): " + ", ".join("%s %.1f" % (names[i - 1], R[i]) for i in sorted(R)))


if __name__ == "__main__":
    main()
