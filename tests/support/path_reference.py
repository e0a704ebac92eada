"""Independent reference for the chains of lines, arcs and clothoids: the built-in shapes'
segment tables derived again from their definitions (the book's "Paths"), the geometry by
adaptive quadrature of the heading (scipy's quad, not the FMU's Taylor pieces), and the
paper's reduced error model with the projection's arc length s as a state:

    s' = v cos e_theta / (1 - c_r e_y),  e_y' = v sin e_theta,  e_theta' = omega - c_r s',

eq. (18), (20), under eq. (22), (32), (33), with c_r(s) and c_r'(s) from the segment table
and omega_d' by a complex step of eq. (22) along them. Integrated joint to joint (the
right-hand side is not smooth there), v held at v_ref as the speed loop does for c = 0.
"""
import warnings

import numpy as np
from scipy.integrate import IntegrationWarning, quad, solve_ivp
from scipy.optimize import brentq, minimize_scalar

from reference import PAPER

# ---- segments: (length, curvature at start, curvature at end) ----


def line(length):
    return (length, 0.0, 0.0)


def arc(length, k):
    return (length, k, k)


def clothoid(length, k0, k1):
    return (length, k0, k1)


def _heading(th0, seg, u):
    length, k0, k1 = seg
    return th0 + k0 * u + 0.5 * (k1 - k0) / length * u * u


def _advance(pose, seg, u):
    """The pose u along `seg` from `pose` = (x, y, heading), by quadrature."""
    x0, y0, th0 = pose
    if u == 0.0:
        return pose
    opts = dict(epsabs=1e-14, epsrel=1e-13, limit=400)
    with warnings.catch_warnings():
        # quad says when rounding keeps it from 1e-14; it is then at rounding
        warnings.simplefilter("ignore", IntegrationWarning)
        dx = quad(lambda w: np.cos(_heading(th0, seg, w)), 0.0, u, **opts)[0]
        dy = quad(lambda w: np.sin(_heading(th0, seg, w)), 0.0, u, **opts)[0]
    return (x0 + dx, y0 + dy, _heading(th0, seg, u))


class Chain:
    def __init__(self, start, segments):
        self.segments = list(segments)
        self.starts = [start]
        self.s0 = [0.0]
        for seg in self.segments:
            self.starts.append(_advance(self.starts[-1], seg, seg[0]))
            self.s0.append(self.s0[-1] + seg[0])
        self.length = self.s0[-1]
        end, first = self.starts[-1], self.starts[0]
        turn = (end[2] - first[2] + np.pi) % (2 * np.pi) - np.pi
        self.closed = (np.hypot(end[0] - first[0], end[1] - first[1]) <= 1e-9
                       and abs(turn) <= 1e-9
                       and abs(self.segments[-1][2] - self.segments[0][1]) <= 1e-9)

    def joints(self):
        return self.s0[1:-1]

    def locate(self, s, before=False):
        """(segment index or -1 / n for the extensions, offset into it) of s; at a joint the
        segment that starts there, or (`before`) the one that ends there."""
        if self.closed:
            s = s % self.length
            if before and s == 0.0:
                s = self.length
        if s < 0.0 or (before and s == 0.0):
            return -1, s
        if s > self.length or (not before and s == self.length):
            return len(self.segments), s - self.length
        side = "left" if before else "right"
        k = min(int(np.searchsorted(self.s0, s, side=side)) - 1, len(self.segments) - 1)
        return k, s - self.s0[k]

    def curvature(self, s, before=False):
        """c_r and c_r' at s (0 on the extensions)."""
        k, u = self.locate(s, before)
        if k < 0 or k >= len(self.segments):
            return 0.0, 0.0
        length, k0, k1 = self.segments[k]
        rate = (k1 - k0) / length
        return k0 + rate * u, rate

    def pose(self, s):
        k, u = self.locate(s)
        if k < 0:
            x, y, th = self.starts[0]
            return (x + u * np.cos(th), y + u * np.sin(th), th)
        if k >= len(self.segments):
            x, y, th = self.starts[-1]
            return (x + u * np.cos(th), y + u * np.sin(th), th)
        return _advance(self.starts[k], self.segments[k], u)


# ---- the built-in shapes, from their definitions ----


def lane_change(R=2.0, W=3.5, L=10.0):
    k = np.sign(W) / R

    def pair(lc):
        return Chain((0.0, 0.0, 0.0), [clothoid(lc, 0.0, k), clothoid(lc, k, 0.0)]).starts[-1][1]

    most = R * np.pi / 6
    at_most = 2 * pair(most)
    if abs(W) >= abs(at_most):
        lc, middle = most, (abs(W) - abs(at_most)) / np.sin(np.pi / 6)
    else:
        lc, middle = brentq(lambda lc: abs(2 * pair(lc)) - abs(W), 1e-9, most, xtol=1e-15), 0.0
    segs = [line(L), clothoid(lc, 0.0, k), clothoid(lc, k, 0.0)]
    if middle > 0:
        segs.append(line(middle))
    segs += [clothoid(lc, 0.0, -k), clothoid(lc, -k, 0.0), line(L)]
    return Chain((0.0, 0.0, 0.0), segs)


def figure_eight(R=2.0):
    k, lc, la = 1 / R, R, R * (1.5 * np.pi - 1)
    start = (0.0, 0.0, np.pi / 4)
    half = Chain(start, [clothoid(lc, 0.0, k), arc(la / 2, k)])
    a = -np.sqrt(2) * half.starts[-1][0]
    return Chain(start, [line(a), clothoid(lc, 0, k), arc(la, k), clothoid(lc, k, 0),
                         line(2 * a), clothoid(lc, 0, -k), arc(la, -k), clothoid(lc, -k, 0),
                         line(a)])


def rounded_rectangle(R=2.0, L=10.0):
    k, lc = 1 / R, R * np.pi / 4
    corner = [clothoid(lc, 0, k), arc(R * np.pi / 4, k), clothoid(lc, k, 0)]
    segs = [line(L / 2)]
    for side in (L / 2, L, L / 2, L / 2):
        segs += corner + [line(side)]
    return Chain((0.0, 0.0, 0.0), segs)


SHAPES = {2: lane_change, 3: figure_eight, 4: rounded_rectangle}

# ---- files: an OpenDRIVE plan view or a segment table of a chain ----


def xodr_text(chain):
    """An OpenDRIVE 1.8 document whose first road's plan view is `chain`, each geometry's
    start pose from this module's quadrature."""
    rows = []
    for (x, y, hdg), s0, (length, k0, k1) in zip(chain.starts, chain.s0, chain.segments):
        if k0 == k1 == 0.0:
            shape = "<line/>"
        elif k0 == k1:
            shape = f'<arc curvature="{k0!r}"/>'
        else:
            shape = f'<spiral curvStart="{k0!r}" curvEnd="{k1!r}"/>'
        rows.append(f'      <geometry s="{s0!r}" x="{x!r}" y="{y!r}" hdg="{hdg!r}" '
                    f'length="{length!r}">{shape}</geometry>')
    geometries = "\n".join(rows)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenDRIVE>
  <header revMajor="1" revMinor="8" name="path" version="1"/>
  <road name="reference" length="{chain.length!r}" id="1" junction="-1">
    <planView>
{geometries}
    </planView>
  </road>
</OpenDRIVE>
"""


def csv_text(chain):
    x, y, hdg = chain.starts[0]
    rows = [f"{x!r},{y!r},{hdg!r}"]
    for length, k0, k1 in chain.segments:
        kind = "line" if k0 == k1 == 0.0 else "arc" if k0 == k1 else "clothoid"
        rows.append(f"{kind},{length!r},{k0!r},{k1!r}")
    return "# x,y,heading; then kind,length,curvature_start,curvature_end\n" + "\n".join(rows) + "\n"


def s_bend():
    """A line, clothoids, a left and a right arc, G2: the shipped s-bend.xodr."""
    k = 0.4
    return Chain((1.0, -2.0, 0.3), [line(6.0), clothoid(2.5, 0.0, k), arc(3.0, k),
                                    clothoid(5.0, k, -k), arc(2.0, -k), clothoid(2.5, -k, 0.0),
                                    line(8.0)])


def chicane():
    """Lines and arcs of both signs that meet with curvature jumps (G1, not G2): the shipped
    chicane.xodr."""
    return Chain((0.0, 0.0, 0.0), [line(8.0), arc(3.0, 0.25), arc(6.0, -0.25), arc(3.0, 0.25),
                                   line(10.0)])


def warehouse_loop():
    """A closed loop of 12 m by 6 m straights and clothoid-arc-clothoid corners of radius
    1.5 m: the shipped warehouse-loop.csv."""
    k, lc = 1 / 1.5, 1.5 * np.pi / 4
    corner = [clothoid(lc, 0.0, k), arc(1.5 * np.pi / 4, k), clothoid(lc, k, 0.0)]
    segs = [line(6.0)]
    for side in (6.0, 12.0, 6.0, 6.0):
        segs += corner + [line(side)]
    return Chain((0.0, 0.0, 0.0), segs)


SHIPPED = {"s-bend.xodr": s_bend, "chicane.xodr": chicane, "warehouse-loop.csv": warehouse_loop}


def write_shipped(folder):
    """Writes the shipped example files (`python tests/support/path_reference.py FOLDER`)."""
    import pathlib
    for name, make in SHIPPED.items():
        text = xodr_text(make()) if name.endswith(".xodr") else csv_text(make())
        (pathlib.Path(folder) / name).write_text(text)

# ---- the reduced error model with s as a state ----


def rhs(_t, z, chain, p):
    s, e_y, e_theta, e_omega, rho_hat = z
    v = p["v"]
    a = p["b"] / (2.0 * p["r"] * p["J"])
    c, rate = chain.curvature(s)
    s_ref = s

    def omega_d(e_y, e_theta, s):  # eq. (22), c_r linear in s about the real s
        c_r = c + rate * (s - s_ref)
        s_dot = v * np.cos(e_theta) / (1.0 - c_r * e_y)
        return -e_y * v + c_r * s_dot - p["k1"] * e_theta

    d = 1.0 - c * e_y
    s_dot = v * np.cos(e_theta) / d
    w_d = omega_d(e_y, e_theta, s)
    omega = w_d + e_omega
    e_y_dot = v * np.sin(e_theta)
    e_theta_dot = omega - c * s_dot
    h = 1e-30
    w_d_dot = np.imag(omega_d(e_y + 1j * h * e_y_dot, e_theta + 1j * h * e_theta_dot,
                              s + 1j * h * s_dot)) / h
    w = -p["k2"] * e_omega + w_d_dot
    return [s_dot, e_y_dot, e_theta_dot, a * rho_hat * w - w_d_dot, -p["gamma"] * e_omega * w]


def omega_d_at(chain, s, e_y, e_theta, v, k1, before=False):
    """omega_d of eq. (22) at s, with the curvature of the segment that ends there when
    `before` (a joint where the curvature jumps)."""
    c = chain.curvature(s, before)[0]
    return -e_y * v + c * v * np.cos(e_theta) / (1.0 - c * e_y) - k1 * e_theta


def solve(chain, t_eval, **overrides):
    """e_y, e_theta, e_omega, rho_hat, s, x, y at `t_eval`, integrated from joint to joint."""
    p = dict(PAPER, **overrides)
    z = np.array([0.0, p["e_y0"], p["e_theta0"], p["e_omega0"], 1.0 / p["a_hat0"]])
    t_eval = np.asarray(t_eval)
    out = np.empty((len(t_eval), 5))
    t, i = t_eval[0], 0
    period = chain.length if chain.closed else np.inf
    joints = np.array([0.0, *chain.joints()] + ([chain.length] if chain.closed else []))
    while i < len(t_eval):
        # the next joint ahead of s (joints repeat with the period of a closed chain)
        base = np.floor(z[0] / period) * period if chain.closed else 0.0
        ahead = [base + j for j in joints if base + j > z[0] + 1e-12]
        if chain.closed:
            ahead.append(base + period)
        nxt = min(ahead) if ahead else np.inf

        def joint(_t, zz, *_args, nxt=nxt):
            return zz[0] - nxt
        joint.terminal, joint.direction = True, 1
        te = t_eval[i:]
        sol = solve_ivp(rhs, (t, t_eval[-1]), z, method="DOP853", t_eval=te, rtol=1e-13,
                        atol=1e-13, args=(chain, p), events=joint if np.isfinite(nxt) else None)
        assert sol.status >= 0, sol.message
        n = sol.y.shape[1]
        out[i:i + n] = sol.y.T
        i += n
        if sol.status == 1:
            t, z = sol.t_events[0][0], sol.y_events[0][0].copy()
            z[0] = nxt  # exactly on the joint: the next piece starts past it
            # omega is continuous: a jump of c_r moves omega_d, and e_omega by as much
            args = (z[1], z[2], p["v"], p["k1"])
            z[3] += omega_d_at(chain, nxt, *args, before=True) - omega_d_at(chain, nxt, *args)
        else:
            break
    s, e_y, e_theta, e_omega, rho_hat = out.T
    return dict(s=s, e_y=e_y, e_theta=e_theta, e_omega=e_omega, rho_hat=rho_hat)


def positions(chain, s, e_y):
    """x, y of P from the projection's s and e_y: R plus e_y along the left normal."""
    x, y, th = np.array([chain.pose(si) for si in s]).T
    return x - e_y * np.sin(th), y + e_y * np.cos(th)


if __name__ == "__main__":
    import sys
    write_shipped(sys.argv[1])


def nearest_distance(chain, x, y, s_guess, window=0.5):
    """The least distance from (x, y) to the chain within `window` of arc length around
    s_guess (the branch being followed), by bounded scalar minimization."""
    f = lambda s: np.hypot(x - chain.pose(s)[0], y - chain.pose(s)[1])
    res = minimize_scalar(f, bounds=(s_guess - window, s_guess + window), method="bounded",
                          options=dict(xatol=1e-12))
    return res.fun


# ---- a plan view of posed segments: gaps and kinks at joints (the book's "Paths") ----


class Cubic:
    """OpenDRIVE's paramPoly3 in its frame: u(p), v(p) cubics (coefficients a..d), p in
    [0, p_end]. Its length by quad of the speed; the parameter of an arc length from
    dp/ds = 1 / |(u', v')| by DOP853 (dense output), not the FMU's series."""

    def __init__(self, u, v, p_end):
        self.u, self.v, self.p_end = [float(c) for c in u], [float(c) for c in v], float(p_end)
        opts = dict(epsabs=1e-14, epsrel=1e-14, limit=400)
        with warnings.catch_warnings():
            # quad says when rounding keeps it from 1e-14; it is then at rounding
            warnings.simplefilter("ignore", IntegrationWarning)
            self.length = quad(self.speed, 0.0, self.p_end, **opts)[0]
        self.p_of = solve_ivp(lambda _s, p: [1.0 / self.speed(p[0])], (0.0, self.length),
                              [0.0], method="DOP853", rtol=1e-13, atol=1e-15,
                              dense_output=True).sol

    @staticmethod
    def _d(c, p, n):
        """The n-th derivative of the cubic c at p."""
        a, b, cc, d = c
        return [a + p * (b + p * (cc + p * d)), b + p * (2 * cc + 3 * d * p), 2 * cc + 6 * d * p,
                6 * d][n]

    def speed(self, p):
        return np.hypot(self._d(self.u, p, 1), self._d(self.v, p, 1))

    def pose(self, frame, s):
        """x, y, heading at arc length s (0 <= s <= length), in the plane."""
        p = float(self.p_of(s)[0])
        x0, y0, h0 = frame
        u, v = self._d(self.u, p, 0), self._d(self.v, p, 0)
        du, dv = self._d(self.u, p, 1), self._d(self.v, p, 1)
        return (x0 + u * np.cos(h0) - v * np.sin(h0), y0 + u * np.sin(h0) + v * np.cos(h0),
                h0 + np.arctan2(dv, du))

    def curvature(self, s):
        """c and dc/ds at arc length s."""
        p = float(self.p_of(s)[0])
        d = [[self._d(c, p, n) for n in (1, 2, 3)] for c in (self.u, self.v)]
        (u1, u2, u3), (v1, v2, v3) = d
        cross, sq = u1 * v2 - v1 * u2, u1 * u1 + v1 * v1
        sigma = np.sqrt(sq)
        c = cross / sigma ** 3
        dc_dp = (u1 * v3 - v1 * u3) / sigma ** 3 - 3 * cross * (u1 * u2 + v1 * v2) / sigma ** 5
        return c, dc_dp / sigma


def seg_length(seg):
    return seg.length if isinstance(seg, Cubic) else seg[0]


def seg_pose(pose, seg, u):
    """The pose u along the segment posed at `pose` (a cubic's: its frame)."""
    return seg.pose(pose, u) if isinstance(seg, Cubic) else _advance(pose, seg, u)


def seg_curvature(seg, u):
    if isinstance(seg, Cubic):
        return seg.curvature(u)
    length, k0, k1 = seg
    return k0 + (k1 - k0) / length * u, (k1 - k0) / length


class PosedRoad:
    """Segments (and Cubics) each placed at its own pose, as OpenDRIVE's <geometry>; a joint
    whose start is off the previous end by more than 1e-9 m or rad is a break. Between two
    breaks (a side) the road is those segments, continued past the side's ends on the circle
    of their end curvature. s is the arc length the projection travels, continuous through a
    break; the foot point there moves to the next side, offset by its along-distance."""

    def __init__(self, poses, segments):
        self.poses, self.segments = list(poses), list(segments)
        self.s0 = [0.0]
        for seg in self.segments:
            self.s0.append(self.s0[-1] + seg_length(seg))
        self.length = self.s0[-1]
        self.starts = [seg_pose(p, seg, 0.0) for p, seg in zip(self.poses, self.segments)]
        self.ends = [seg_pose(p, seg, seg_length(seg))
                     for p, seg in zip(self.poses, self.segments)]
        self.breaks = []
        for k in range(1, len(self.segments)):
            (x, y, h), (ex, ey, eh) = self.starts[k], self.ends[k - 1]
            turn = (h - eh + np.pi) % (2 * np.pi) - np.pi
            if np.hypot(x - ex, y - ey) > 1e-9 or abs(turn) > 1e-9:
                self.breaks.append(k)

    def side(self, s):
        """(first, last) segment of the side that progress s is on (at a break, the next)."""
        first, last = 0, len(self.segments) - 1
        for k in self.breaks:
            if self.s0[k] <= s:
                first = k
            else:
                last = k - 1
                break
        return first, last

    def geometry(self, side, f):
        """x, y, heading, curvature, curvature rate of the side at arc length f; past the
        side's ends, the circle (or line) of the end's curvature."""
        first, last = side
        if f < self.s0[first]:
            c = seg_curvature(self.segments[first], 0.0)[0]
            return (*_advance(self.starts[first], arc(1.0, c), f - self.s0[first]), c, 0.0)
        if f >= self.s0[last + 1]:
            seg = self.segments[last]
            c = seg_curvature(seg, seg_length(seg))[0]
            return (*_advance(self.ends[last], arc(1.0, c), f - self.s0[last + 1]), c, 0.0)
        k = first + int(np.searchsorted(self.s0[first + 1:last + 1], f, side="right"))
        seg, u = self.segments[k], f - self.s0[k]
        return (*seg_pose(self.poses[k], seg, u), *seg_curvature(seg, u))

    def foot(self, side, x, y, guess):
        """The arc length of the foot of (x, y) on the side, near `guess`."""
        def along(f):
            rx, ry, h = self.geometry(side, f)[:3]
            return (x - rx) * np.cos(h) + (y - ry) * np.sin(h)
        return brentq(along, guess - 0.5, guess + 0.5, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def _omega_d(c, e_y, e_theta, v, k1):
    return -e_y * v + c * v * np.cos(e_theta) / (1.0 - c * e_y) - k1 * e_theta


def solve_posed(road, t_eval, **overrides):
    """As `solve`, on a PosedRoad: the reduced model with the foot at s + delta, delta the
    offset taken at the last break; at a break P and its heading are kept and projected on
    the next side (e_y, e_theta and delta move, omega is continuous); at a joint inside a
    side, as `solve`. Also returns x, y of P."""
    p = dict(PAPER, **overrides)
    v, k1 = p["v"], p["k1"]
    z = np.array([0.0, p["e_y0"], p["e_theta0"], p["e_omega0"], 1.0 / p["a_hat0"]])
    delta, side = 0.0, road.side(0.0)
    t_eval = np.asarray(t_eval)
    out = np.empty((len(t_eval), 7))
    t, i = t_eval[0], 0

    def chain_at(delta, side):
        class At:  # the curvature `rhs` reads, at the foot
            @staticmethod
            def curvature(s, before=False):
                return road.geometry(side, s + delta)[3:]
        return At

    while i < len(t_eval):
        first, last = side
        # the side's joints where the foot passes them, its ends among them (G2 with the
        # continuations: the curvature's rate changes there), and the break that ends it
        inner = [road.s0[k] - delta for k in range(first, last + 2)]
        edge = [road.s0[last + 1]] if last + 1 < len(road.segments) else []
        ahead = [j for j in inner + edge if j > z[0] + 1e-12]
        nxt = min(ahead) if ahead else np.inf

        def joint(_t, zz, *_args, nxt=nxt):
            return zz[0] - nxt
        joint.terminal, joint.direction = True, 1
        te = t_eval[i:]
        sol = solve_ivp(rhs, (t, t_eval[-1]), z, method="DOP853", t_eval=te, rtol=1e-13,
                        atol=1e-13, args=(chain_at(delta, side), p),
                        events=joint if np.isfinite(nxt) else None)
        assert sol.status >= 0, sol.message
        n = np.shape(sol.y)[1] if np.size(sol.y) else 0  # no output time before the event
        for j in range(n):
            s, e_y = sol.y[0, j], sol.y[1, j]
            x, y, h = road.geometry(side, s + delta)[:3]
            out[i + j] = [*sol.y[:, j], x - e_y * np.sin(h), y + e_y * np.cos(h)]
        i += n
        if sol.status != 1:
            break
        t, z = sol.t_events[0][0], sol.y_events[0][0].copy()
        z[0] = nxt
        f = nxt + delta
        if edge and nxt == edge[0]:
            # a break: P and theta kept, projected on the next side
            x, y, h, c, _ = road.geometry(side, f)
            px, py, theta = x - z[1] * np.sin(h), y + z[1] * np.cos(h), h + z[2]
            w_before = _omega_d(c, z[1], z[2], v, k1)
            side = road.side(nxt)
            f_new = road.foot(side, px, py, nxt)
            xn, yn, hn, cn, _ = road.geometry(side, f_new)
            z[1] = -(px - xn) * np.sin(hn) + (py - yn) * np.cos(hn)
            z[2] = (theta - hn + np.pi) % (2 * np.pi) - np.pi
            delta = f_new - nxt
            z[3] += w_before - _omega_d(cn, z[1], z[2], v, k1)
        elif first < (k := inner.index(nxt) + first) <= last:
            before = road.segments[k - 1]
            c_before = seg_curvature(before, seg_length(before))[0]
            c = seg_curvature(road.segments[k], 0.0)[0]
            z[3] += _omega_d(c_before, z[1], z[2], v, k1) - _omega_d(c, z[1], z[2], v, k1)
    s, e_y, e_theta, e_omega, rho_hat, x, y = out.T
    return dict(s=s, e_y=e_y, e_theta=e_theta, e_omega=e_omega, rho_hat=rho_hat, x=x, y=y)


def posed_xodr_text(road):
    """An OpenDRIVE document of the PosedRoad, each geometry at its own pose."""
    rows = []
    for (x, y, hdg), s0, seg in zip(road.poses, road.s0, road.segments):
        if isinstance(seg, Cubic):
            (au, bu, cu, du), (av, bv, cv, dv) = seg.u, seg.v
            # arcLength: p runs over [0, length], the length given (normalized: [0, 1])
            rng, length = ("normalized", seg.length) if seg.p_end == 1.0 else \
                ("arcLength", seg.p_end)
            rows.append(f'      <geometry s="{s0!r}" x="{x!r}" y="{y!r}" hdg="{hdg!r}" '
                        f'length="{length!r}"><paramPoly3 aU="{au!r}" bU="{bu!r}" '
                        f'cU="{cu!r}" dU="{du!r}" aV="{av!r}" bV="{bv!r}" cV="{cv!r}" '
                        f'dV="{dv!r}" pRange="{rng}"/></geometry>')
            continue
        length, k0, k1 = seg
        if k0 == k1 == 0.0:
            shape = "<line/>"
        elif k0 == k1:
            shape = f'<arc curvature="{k0!r}"/>'
        else:
            shape = f'<spiral curvStart="{k0!r}" curvEnd="{k1!r}"/>'
        rows.append(f'      <geometry s="{s0!r}" x="{x!r}" y="{y!r}" hdg="{hdg!r}" '
                    f'length="{length!r}">{shape}</geometry>')
    geometries = "\n".join(rows)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenDRIVE>
  <header revMajor="1" revMinor="8" name="posed" version="1"/>
  <road name="gaps" length="{road.length!r}" id="7" junction="-1">
    <planView>
{geometries}
    </planView>
  </road>
</OpenDRIVE>
"""


def posed(segments, offsets, start=(0.0, 0.0, 0.0)):
    """A PosedRoad of `segments` from `start`, where `offsets[k]` (along, aside, turn) places
    segment k off the previous one's end (None: on it); a Cubic there starts at its frame's
    origin along its heading (aU = aV = bV = 0)."""
    poses = [tuple(float(q) for q in start)]
    for k in range(1, len(segments)):
        previous = segments[k - 1]
        x, y, h = (float(q) for q in seg_pose(poses[-1], previous, seg_length(previous)))
        if offsets[k] is not None:
            along, aside, turn = offsets[k]
            x, y, h = x + along * np.cos(h) - aside * np.sin(h), \
                y + along * np.sin(h) + aside * np.cos(h), h + turn
        poses.append((float(x), float(y), float(h)))
    return PosedRoad(poses, segments)


def gapped_road():
    """A line, an arc and a clothoid, a line and an arc, joined by a gap with a kink
    (5e-3 m: 3e-3 along, 4e-3 aside; 6e-3 rad), a hole with a kink (5e-3 m ahead, -2e-3
    aside; -4e-3 rad) and a kink alone (8e-3 rad): within ASAM's 0.01 m and 0.01 rad."""
    return posed([line(8.0), arc(5.0, 0.2), clothoid(3.0, 0.2, 0.0), line(6.0), arc(4.0, -0.15)],
                 [None, (3e-3, 4e-3, 6e-3), None, (5e-3, -2e-3, -4e-3), (0.0, 0.0, 8e-3)])


def param_poly3_road():
    """A line, a paramPoly3 lane change of 1.5 m over p in [0, 1] (normalized), a line, a
    paramPoly3 left bend over p in [0, 10] (arcLength) and a line, all G1: the curvature
    jumps at each joint."""
    change = Cubic([0.0, 12.0, 0.0, 0.0], [0.0, 0.0, 4.5, -3.0], 1.0)
    bend = Cubic([0.0, 1.0, 0.0, -4e-4], [0.0, 0.0, 0.02, 0.0], 10.0)
    return posed([line(2.0), change, line(1.0), bend, line(6.0)], [None] * 5)
