"""Geometry for the metrics: Fossen zyx rotations, oriented boxes, distances, the track.

Frames as in DESIGN.md: W is North-East-Down, x = north, y = east, z = down.
Vectors are 3-tuples; a rotation is a tuple of three rows. The vectorised forms (numpy arrays of
every tick) do the same IEEE operations in the same order, so they agree with the scalar ones bit
for bit: they decide which ticks the exact scalar routines are run on.
"""
import math

import numpy as np


def rotation_zyx(roll, pitch, yaw):
    """R_W_B = Rz(yaw)·Ry(pitch)·Rx(roll) (Fossen's zyx angles), as rows."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def rotations_zyx(roll, pitch, yaw):
    """rotation_zyx of every tick: an (n, 3, 3) array from arrays of angles, the same products of
    math.cos and math.sin (not numpy's, whose last bit may differ) taken elementwise."""
    def each(f, a):
        return np.fromiter(map(f, a.tolist()), dtype=float, count=len(a))
    cr, sr = each(math.cos, roll), each(math.sin, roll)
    cp, sp = each(math.cos, pitch), each(math.sin, pitch)
    cy, sy = each(math.cos, yaw), each(math.sin, yaw)
    R = np.empty((len(roll), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -sp, cp * sr, cp * cr
    return R


def norms(D):
    """norm of each row of an (n, 3) array."""
    return np.sqrt(D[:, 0] * D[:, 0] + D[:, 1] * D[:, 1] + D[:, 2] * D[:, 2])


def transpose_apply_each(R, D):
    """transpose_apply of each row: R (n, 3, 3), D (n, 3)."""
    out = np.empty_like(D)
    for i in range(3):
        out[:, i] = R[:, 0, i] * D[:, 0] + R[:, 1, i] * D[:, 1] + R[:, 2, i] * D[:, 2]
    return out


def supports(R, h, U):
    """Box.support of boxes with rotations R (n, 3, 3) and half extents h along unit axes U (n, 3)."""
    terms = [h[i] * np.abs(R[:, 0, i] * U[:, 0] + R[:, 1, i] * U[:, 1] + R[:, 2, i] * U[:, 2])
             for i in range(3)]
    return terms[0] + terms[1] + terms[2]


def centre_line_gaps(Pa, Ra, ha, Pb, Rb, hb):
    """centre_line_gap of box pairs given as rows: centres P (n, 3), rotations R, half extents h."""
    D = Pb - Pa
    n = norms(D)
    with np.errstate(divide="ignore", invalid="ignore"):
        U = D / n[:, None]
        gap = n - supports(Ra, ha, U) - supports(Rb, hb, U)
    gap[n == 0.0] = -np.inf
    return gap


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def transpose_apply(R, v):
    """R^T v: a W vector in the body frame."""
    return (R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2])


def apply(R, v):
    return (dot(R[0], v), dot(R[1], v), dot(R[2], v))


class Box:
    """An oriented box: centre c in W, rotation R_W_B, half extents h along the body axes."""
    __slots__ = ("c", "R", "h", "axes")

    def __init__(self, centre, R, size):
        self.c = tuple(centre)
        self.R = R
        self.h = (size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
        # the body axes in W are the columns of R
        self.axes = tuple((R[0][i], R[1][i], R[2][i]) for i in range(3))

    def corners(self):
        out = []
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                for sz in (-1.0, 1.0):
                    u = (sx * self.h[0], sy * self.h[1], sz * self.h[2])
                    p = apply(self.R, u)
                    out.append((self.c[0] + p[0], self.c[1] + p[1], self.c[2] + p[2]))
        return out

    def edges(self):
        """The 12 edges as (start, end) pairs of corners."""
        corners = self.corners()  # index = 4·ix + 2·iy + iz
        out = []
        for i in range(8):
            for bit in (4, 2, 1):
                if not i & bit:
                    out.append((corners[i], corners[i | bit]))
        return out

    def support(self, axis):
        """Half the box's extent along a unit axis."""
        return (self.h[0] * abs(dot(self.axes[0], axis)) + self.h[1] * abs(dot(self.axes[1], axis))
                + self.h[2] * abs(dot(self.axes[2], axis)))


def point_box_signed_distance(p, box):
    """Distance from p to the solid box; inside, minus the distance to the nearest face."""
    d = sub(p, box.c)
    u = transpose_apply(box.R, d)
    outside2 = 0.0
    inside_margin = math.inf
    for i in range(3):
        excess = abs(u[i]) - box.h[i]
        if excess > 0.0:
            outside2 += excess * excess
        else:
            inside_margin = min(inside_margin, -excess)
    if outside2 > 0.0:
        return math.sqrt(outside2)
    return -inside_margin


def sphere_box_clearance(centre, radius, box):
    """Surface-to-surface distance of a sphere and a box; negative when they overlap."""
    return point_box_signed_distance(centre, box) - radius


def segment_distance(p1, q1, p2, q2):
    """Shortest distance between segments p1q1 and p2q2."""
    d1 = sub(q1, p1)
    d2 = sub(q2, p2)
    r = sub(p1, p2)
    a = dot(d1, d1)
    e = dot(d2, d2)
    f = dot(d2, r)
    eps = 1e-18
    if a <= eps and e <= eps:
        return norm(r)
    if a <= eps:
        s, t = 0.0, min(1.0, max(0.0, f / e))
    else:
        c = dot(d1, r)
        if e <= eps:
            t, s = 0.0, min(1.0, max(0.0, -c / a))
        else:
            b = dot(d1, d2)
            denom = a * e - b * b
            s = min(1.0, max(0.0, (b * f - c * e) / denom)) if denom > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, min(1.0, max(0.0, -c / a))
            elif t > 1.0:
                t, s = 1.0, min(1.0, max(0.0, (b - c) / a))
    c1 = (p1[0] + d1[0] * s, p1[1] + d1[1] * s, p1[2] + d1[2] * s)
    c2 = (p2[0] + d2[0] * t, p2[1] + d2[1] * t, p2[2] + d2[2] * t)
    return norm(sub(c1, c2))


def axis_gap(a, b, axis):
    """Gap between the boxes' projections on a unit axis: a lower bound of their distance."""
    return abs(dot(sub(b.c, a.c), axis)) - a.support(axis) - b.support(axis)


def centre_line_gap(a, b):
    """axis_gap on the line through the centres (cheap; a lower bound of the distance)."""
    d = sub(b.c, a.c)
    n = norm(d)
    if n == 0.0:
        return -math.inf
    axis = (d[0] / n, d[1] / n, d[2] / n)
    return n - a.support(axis) - b.support(axis)


def separating_gap(a, b):
    """The largest projection gap over the 15 separating axes of two boxes. Negative when the
    boxes overlap, and then minus the smallest overlap (a penetration depth)."""
    axes = list(a.axes) + list(b.axes)
    for u in a.axes:
        for v in b.axes:
            w = cross(u, v)
            n = norm(w)
            if n > 1e-9:
                axes.append((w[0] / n, w[1] / n, w[2] / n))
    return max(axis_gap(a, b, axis) for axis in axes)


def box_box_distance(a, b):
    """Surface distance of two solid boxes; when they overlap, minus the penetration depth
    (the smallest overlap over the separating axes). Two disjoint convex polyhedra have a
    closest pair that is vertex–solid or edge–edge, so those pairs give the exact distance."""
    gap = separating_gap(a, b)
    if gap < 0.0:
        return gap
    best = math.inf
    for p in a.corners():
        best = min(best, point_box_signed_distance(p, b))
    for p in b.corners():
        best = min(best, point_box_signed_distance(p, a))
    for e1 in a.edges():
        for e2 in b.edges():
            best = min(best, segment_distance(e1[0], e1[1], e2[0], e2[1]))
    return max(best, gap)


class Track:
    """The desired track: the polyline of waypoints (north, east) in W. A point's along-track
    coordinate s and signed cross-track distance e (positive to starboard, i.e. to the right
    looking along the track) come from its nearest segment; the first and last legs extend
    beyond their ends."""

    def __init__(self, waypoints):
        pts = [(float(w[0]), float(w[1])) for w in waypoints]
        self.waypoints = pts
        self.legs = []  # (start, unit direction, length, s at start)
        s = 0.0
        for a, b in zip(pts, pts[1:]):
            dn, de = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dn, de)
            if length == 0.0:
                continue
            self.legs.append((a, (dn / length, de / length), length, s))
            s += length
        self.length = s

    def project(self, north, east):
        """(s, e) of a horizontal position."""
        if not self.legs:
            return (0.0, 0.0)
        best = None
        last = len(self.legs) - 1
        for i, (a, d, length, s0) in enumerate(self.legs):
            rn, re = north - a[0], east - a[1]
            t = rn * d[0] + re * d[1]
            if i > 0:
                t = max(t, 0.0)
            if i < last:
                t = min(t, length)
            fn, fe = rn - t * d[0], re - t * d[1]
            dist = math.hypot(fn, fe)
            if best is None or dist < best[0] - 1e-12:
                side = d[0] * re - d[1] * rn  # > 0: starboard of the leg
                best = (dist, s0 + t, math.copysign(dist, side) if dist > 0.0 else 0.0)
        return (best[1], best[2])

    def direction_at(self, s):
        """Unit direction (north, east) of the leg holding along-track coordinate s."""
        for a, d, length, s0 in self.legs:
            if s <= s0 + length:
                return d
        return self.legs[-1][1] if self.legs else (1.0, 0.0)


# ---- vectorised distances of the arm's links (metrics.clearances; shapes as Bullet's) ----------

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def points_box_signed_distances(P, C, R, h):
    """point_box_signed_distance of each row: points P (n, 3) against boxes centred at C (n, 3),
    turned by R (n, 3, 3), half extents h (3 values)."""
    excess = np.abs(transpose_apply_each(R, P - C)) - np.asarray(h, dtype=float)
    outside = norms(np.maximum(excess, 0.0))
    deepest = excess.max(axis=1)
    return np.where(deepest > 0.0, outside, deepest)


def segments_box_signed_distances(A, B, C, R, h, iterations=64):
    """The smallest points_box_signed_distances over each segment AB (rows of A, B) against its
    box. A convex body's signed distance is convex along a line, so a golden-section search on
    the segment's parameter finds the minimum (to GOLDEN**iterations of the segment's length,
    below 1e-13 of it at 64); both ends are checked too."""
    D = B - A

    def at(t):
        return points_box_signed_distances(A + D * t[:, None], C, R, h)

    lo, hi = np.zeros(len(A)), np.ones(len(A))
    x1, x2 = hi - GOLDEN, lo + GOLDEN
    f1, f2 = at(x1), at(x2)
    for _ in range(iterations):
        left = f1 < f2  # the minimum lies in [lo, x2]: x1 becomes the new x2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x_new = np.where(left, hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo))
        f_new = at(x_new)
        x1, x2 = np.where(left, x_new, x2), np.where(left, x1, x_new)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
    ends = np.minimum(at(np.zeros(len(A))), at(np.ones(len(A))))
    return np.minimum(np.minimum(f1, f2), ends)


def segments_box_lower_bounds(A, B, C, R, h):
    """A cheap lower bound of segments_box_signed_distances, from the signed distance f at the
    ends and the middle: f is convex along the segment (so beyond the middle it stays above the
    line through the other half's ends) and changes by at most the segment's length L (f is
    1-Lipschitz), so each half stays above f(middle) + min(0, max(f(middle) − f(far end), −L/2)).
    Exact for a segment of length 0 (a point)."""
    f0 = points_box_signed_distances(A, C, R, h)
    f1 = points_box_signed_distances(B, C, R, h)
    fm = points_box_signed_distances((A + B) / 2.0, C, R, h)
    half = norms(B - A) / 2.0
    drop = np.minimum(np.maximum(fm - np.maximum(f0, f1), -half), 0.0)
    return fm + drop


def points_cylinder_signed_distances(P, A, B, radius, margin=0.0):
    """Distance from each point P (n, 3) to the solid cylinder of `radius` on the axis AB (rows),
    flat-ended with its rims rounded by `margin` as Bullet's btCylinderShapeZ (the cylinder shrunk
    by margin on every side, swept by a sphere of radius margin); inside, minus the distance to
    the nearest face."""
    D = B - A
    length = norms(D)
    U = D / length[:, None]
    W = P - (A + B) / 2.0
    h = W[:, 0] * U[:, 0] + W[:, 1] * U[:, 1] + W[:, 2] * U[:, 2]
    axial = np.abs(h) - (length / 2.0 - margin)
    radial = norms(W - h[:, None] * U) - (radius - margin)
    outside = np.sqrt(np.maximum(axial, 0.0) ** 2 + np.maximum(radial, 0.0) ** 2)
    deepest = np.maximum(axial, radial)
    return np.where(deepest > 0.0, outside, deepest) - margin
