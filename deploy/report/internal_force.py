"""How much the vehicles' commanded forces fight each other through the welded object.

Each vehicle's commanded thrusts S (commands.csv) give its force in V through the force rows of
τ = H·S (common/thruster_allocation.hpp: column j of H is [u_j; p_j × u_j], u_j the thruster's
unit direction); turned into W by its attitude (truth.csv) and split along and across the track
at the object's along-track position, then smoothed, the forces of the swarm are compared, per
component c, as Σ_i |c_i| − |Σ_i c_i|: zero when they all push the same way, 2F when two push
against each other with F.
"""
import numpy as np

# [s] the moving mean over each vehicle's components: centred, this long
SMOOTHING_S = 5.0
# [s] cruise starts this long after t = 0 and ends this long before the first vehicle enters d_O
CRUISE_MARGIN_S = 20.0


def force_directions(layout):
    """U (3, m): column j the unit direction of thruster j in V, so F_V = U·S."""
    U = np.array([[float(x) for x in t["direction"]] for t in layout], dtype=float).T
    return U / np.sqrt((U * U).sum(axis=0))


def moving_mean(X, half):
    """The mean of X (rows: series, columns: ticks) over the 2·half + 1 ticks centred on each
    tick, fewer at the ends; NaN cells are left out of the mean (NaN where the window holds none)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    valid = np.isfinite(X)
    pad = ((0, 0), (1, 0))
    total = np.pad(np.cumsum(np.where(valid, X, 0.0), axis=1), pad)
    count = np.pad(np.cumsum(valid, axis=1), pad)
    n = X.shape[1]
    hi = np.minimum(np.arange(n) + half + 1, n)
    lo = np.maximum(np.arange(n) - half, 0)
    c = count[:, hi] - count[:, lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(c > 0, (total[:, hi] - total[:, lo]) / c, np.nan)


def internal_force(components):
    """Σ_i |c_i| − |Σ_i c_i| over the vehicles (rows) of each tick (columns)."""
    return np.abs(components).sum(axis=0) - np.abs(components.sum(axis=0))


def cruise_window(end_t, entered_t):
    """[t0, t1]: from CRUISE_MARGIN_S to CRUISE_MARGIN_S before the first entry into d_O
    (`entered_t`), or before `end_t` (the records' last tick) when nothing entered it."""
    stop = entered_t if entered_t is not None else end_t
    return CRUISE_MARGIN_S, stop - CRUISE_MARGIN_S


def first_entry(T, P, obstacles, d_o):
    """The first time of T (n,) at which a hull origin P (n, 3) comes within d_o of an obstacle's
    surface (centre distance − radius < d_o); None if never."""
    inside = np.zeros(len(T), dtype=bool)
    for o in obstacles:
        D = P - np.asarray(o["center_m"])
        inside |= np.sqrt((D * D).sum(axis=1)) - o["diameter_m"] / 2.0 < d_o
    return float(T[np.argmax(inside)]) if inside.any() else None


def statistics(T, F, window):
    """{"mean", "max"} of F over the ticks T within [t0, t1] where F is known; None without any."""
    t0, t1 = window
    pick = (T >= t0 - 1e-9) & (T <= t1 + 1e-9) & np.isfinite(F)
    if not pick.any():
        return {"mean": None, "max": None}
    return {"mean": float(F[pick].mean()), "max": float(F[pick].max())}
