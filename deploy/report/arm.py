"""The I-AUV's arm as the physics builds it, posed from the joint angles truth.csv records.

Kinematics: common/src/arm_kinematics.cpp, standard (distal) DH, T_i = Rz(q_i + θ_i)·Tz(d_i)·
Tx(a_i)·Rx(α_i), from the arm base B (X_V_B = vehicles.arm.mount, rpy_deg as Fossen zyx) to
L_7 = EE. Shapes: physics_server/src/body_model.cpp, arm_link_geometry: link i with a DH offset
(a_i, d_i) ≠ 0 is a cylinder of vehicles.arm.link_diameter_m, flat-ended, from the origin of
L_(i−1) to that of L_i; the others (Table 2's joints 2, 4, 6) are housings, spheres of that
diameter centred on L_i's origin. Link 7 carries the gripper, welded to the object.

Bullet rounds the edges of its boxes and cylinders: btBoxShape and btCylinderShape keep their
outer size and take a collision margin of 0.1 × their smallest half extent (at most the default
0.04 m), so each is a core shrunk by the margin on every side, swept by a sphere of that radius
(10 mm for Table 2's links: a rim reaches (√2 − 1)·10 mm less far than a sharp one; 15 mm for the
default object). Spheres are exact.
"""
import math

import numpy as np

from geometry import rotation_zyx

JOINTS = 7
# Bullet's btBoxShape and btCylinderShape: setSafeMargin(half extents), CONVEX_DISTANCE_MARGIN
BULLET_DEFAULT_MARGIN_M = 0.04
BULLET_SAFE_MARGIN_MULTIPLIER = 0.1


def bullet_margin_m(half_extents):
    """The collision margin Bullet gives a box or cylinder of these half extents [m]."""
    return min(BULLET_DEFAULT_MARGIN_M, BULLET_SAFE_MARGIN_MULTIPLIER * min(half_extents))
GRIPPER_LINK = JOINTS  # link 7: welded to the object (world.cpp: ColliderRole::kGripper)


class ArmModel:
    """One arm of the scenario's (homogeneous) swarm: its mount, DH rows and link shapes."""

    def __init__(self, mount_position_m, mount_rpy_deg, dh, link_diameter_m):
        """mount: X_V_B's position [m] and Fossen zyx angles [deg]; dh: 7 rows of
        (theta_offset_deg, d_m, a_m, alpha_deg); link_diameter_m: the links' diameter."""
        self.p_V_B = np.array(mount_position_m, dtype=float)
        self.R_V_B = np.array(rotation_zyx(*(math.radians(x) for x in mount_rpy_deg)))
        self.dh = []  # (θ offset [rad], d, a, cos α, sin α)
        self.cylinder = []  # per link: a cylinder (True) or a housing sphere (False)
        self.margin_m = []  # per link: Bullet's rounding of its rims (0 for a sphere)
        self.radius_m = link_diameter_m / 2.0
        for theta, d, a, alpha in dh:
            alpha = math.radians(alpha)
            self.dh.append((math.radians(theta), d, a, math.cos(alpha), math.sin(alpha)))
            # |p_L_pivot| = |(a, d·sin α, d·cos α)| > 1e-9, as arm_link_geometry decides
            length = math.sqrt(a * a + d * d)
            self.cylinder.append(length > 1e-9)
            self.margin_m.append(bullet_margin_m((self.radius_m, length / 2.0)) if length > 1e-9 else 0.0)

    def origins_B(self, Q):
        """The origins of L_0 = B, L_1, ..., L_7 in B for joint angles Q (n, 7): (n, 8, 3)."""
        n = len(Q)
        R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        p = np.zeros((n, 3))
        out = np.empty((n, JOINTS + 1, 3))
        out[:, 0] = p
        for i, (offset, d, a, ca, sa) in enumerate(self.dh):
            theta = Q[:, i] + offset
            ct, st = np.cos(theta), np.sin(theta)
            # p_{i-1}_i = (a·cθ, a·sθ, d) and R_{i-1}_i = Rz(θ)·Rx(α), arm_kinematics.cpp's layout
            step = np.stack([a * ct, a * st, np.full(n, d)], axis=1)
            p = p + np.einsum("nij,nj->ni", R, step)
            T = np.empty((n, 3, 3))
            T[:, 0, 0], T[:, 0, 1], T[:, 0, 2] = ct, -st * ca, st * sa
            T[:, 1, 0], T[:, 1, 1], T[:, 1, 2] = st, ct * ca, -ct * sa
            T[:, 2, 0], T[:, 2, 1], T[:, 2, 2] = 0.0, sa, ca
            R = np.einsum("nij,njk->nik", R, T)
            out[:, i + 1] = p
        return out

    def origins_W(self, P_W_V, R_W_V, Q):
        """The origins of B, L_1, ..., L_7 in W for hull poses (P_W_V (n, 3), R_W_V (n, 3, 3))
        and joint angles Q (n, 7): (n, 8, 3)."""
        p_V = self.p_V_B + np.einsum("ij,nkj->nki", self.R_V_B, self.origins_B(Q))
        return P_W_V[:, None, :] + np.einsum("nij,nkj->nki", R_W_V, p_V)

    def links(self, origins):
        """Each link's shape from origins (n, 8, 3): (link number 1..7, cylinder?, A, B, margin)
        with the axis from A to B for a cylinder and A = B = the centre for a housing."""
        out = []
        for j in range(JOINTS):
            end = origins[:, j + 1]
            start = origins[:, j] if self.cylinder[j] else end
            out.append((j + 1, self.cylinder[j], start, end, self.margin_m[j]))
        return out
