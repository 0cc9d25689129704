"""A UR5-like numeric arm and the matching Pinocchio model, the oracle of the CasADi tests.

The arm is the UR5's standard DH table and link masses with random, physically valid centres of
mass and inertias (and, on request, friction and rotor inertia). The Pinocchio model is
`symdyn.check.oracles.to_pinocchio` with the rotor inertia as armature.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

import symdyn
from symdyn.check.oracles import to_pinocchio
from conftest import random_inertia
from symdyn.model.builders import DH

UR5_D = (0.089159, 0, 0, 0.10915, 0.09465, 0.0823)
UR5_A = (0, -0.425, -0.39225, 0, 0, 0)
UR5_ALPHA = (sp.pi / 2, 0, 0, sp.pi / 2, -sp.pi / 2, 0)
UR5_MASS = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879)


def ur5_like(seed: int = 0, *, friction: bool = False, rotor: bool = False, tool: bool = False) -> symdyn.Robot:
    """The UR5 DH table and masses with random centres of mass and inertias. `friction` adds viscous
    and asymmetric Coulomb friction, `rotor` motor inertias behind gears, `tool` a tool offset."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(6):
        extra = {}
        if friction:
            coulomb = (float(rng.uniform(0.2, 0.4)), -float(rng.uniform(0.2, 0.4)))
            extra.update(viscous=float(rng.uniform(0.1, 0.5)), coulomb=coulomb)
        if rotor:
            extra.update(motor_inertia=float(rng.uniform(1e-5, 5e-5)), gear_ratio=float(rng.uniform(50, 100)))
            if friction:
                G = extra["gear_ratio"]
                extra.update(viscous=extra["viscous"] / G**2, coulomb=tuple(c / G for c in extra["coulomb"]))
        rows.append(
            DH(
                d=UR5_D[i],
                a=UR5_A[i],
                alpha=UR5_ALPHA[i],
                mass=UR5_MASS[i],
                com=tuple(float(c) for c in rng.uniform(-0.1, 0.1, 3)),
                inertia=random_inertia(rng, 0.05),
                **extra,
            )
        )
    T = None
    if tool:
        T = sp.Matrix([[0, -1, 0, 0.01], [1, 0, 0, 0.02], [0, 0, 1, 0.15], [0, 0, 0, 1]])
    return symdyn.from_dh(rows, name="ur5_like", tool=T)


def pinocchio_model(robot: symdyn.Robot):
    """The Pinocchio model of a numeric robot, rotor inertia as `armature`, a frame "tool" at
    `robot.tool` (`symdyn.check.oracles.to_pinocchio`)."""
    return to_pinocchio(robot, armature=True)


def friction(robot: symdyn.Robot, qd) -> np.ndarray:
    """F_i = b_i qd_i + (c+ if qd_i > 0, c- if qd_i < 0, else 0), from the links' data."""
    out = []
    for link, v in zip(robot.links, qd):
        coulomb = float(link.coulomb_pos) if v > 0 else float(link.coulomb_neg) if v < 0 else 0.0
        out.append(float(link.viscous) * v + coulomb)
    return np.array(out)


# symdyn's XX XY XZ YY YZ ZZ MX MY MZ m as indices into Pinocchio's per-body dynamic parameters
# m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz (inertia about the joint-frame origin)
PINOCCHIO_ORDER = (4, 5, 7, 6, 8, 9, 1, 2, 3, 0)


def pinocchio_regressor(pin, model, data, q, qd, qdd) -> np.ndarray:
    """Y in symdyn's standard order, 14 columns per joint: Pinocchio's joint torque regressor
    reordered, then the drive columns qdd_j, qd_j, sign(qd_j), sign(qd_j)^2 in row j (a
    free-flyer's ten columns have no drive columns after them)."""
    q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
    Y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd)
    n = model.nv
    columns = []
    for j in range(model.njoints - 1):
        columns += [Y[:, 10 * j + k] for k in PINOCCHIO_ORDER]
        if model.joints[j + 1].nv != 1:
            continue
        i = model.joints[j + 1].idx_v
        for value in (qdd[i], qd[i], np.sign(qd[i]), np.sign(qd[i]) ** 2):
            e = np.zeros(n)
            e[i] = value
            columns.append(e)
    return np.column_stack(columns)


class PinocchioOracle:
    """The functions of symdyn's CasADi export, computed by Pinocchio (plus friction); the base
    regressor as the columns `base_columns` of Pinocchio's regressor, the task-space terms in the
    Jacobian rows `task_rows` (all six by default)."""

    def __init__(self, robot: symdyn.Robot, base_columns=None, task_rows=tuple(range(6))):
        import pinocchio as pin

        self.pin = pin
        self.robot = robot
        self.base_columns = base_columns
        self.task_rows = list(task_rows)
        self.model = pinocchio_model(robot)
        self.data = self.model.createData()
        self.tool = self.model.getFrameId("tool")

    def mass_matrix(self, q):
        M = self.pin.crba(self.model, self.data, np.asarray(q, float)).copy()
        return np.triu(M) + np.triu(M, 1).T

    def gravity_vector(self, q):
        return self.pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()

    def coriolis_vector(self, q, qd):
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        return self.pin.nonLinearEffects(self.model, self.data, q, qd) - self.gravity_vector(q)

    def coriolis_matrix(self, q, qd):
        return self.pin.computeCoriolisMatrix(self.model, self.data, np.asarray(q, float), np.asarray(qd, float)).copy()

    def friction(self, qd):
        return friction(self.robot, qd)

    def tip_wrench(self, q, f_tip):
        """J^T F_tip, J the tool frame's Jacobian in the tool frame (linear rows first)."""
        J = self.pin.computeFrameJacobian(self.model, self.data, np.asarray(q, float), self.tool, self.pin.LOCAL)
        return J.T @ np.asarray(f_tip, float)

    def inverse_dynamics(self, q, qd, qdd, f_tip):
        q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
        tau = self.pin.rnea(self.model, self.data, q, qd, qdd).copy()
        return tau + self.friction(qd) + self.tip_wrench(q, f_tip)

    def forward_dynamics(self, q, qd, tau, f_tip):
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        h = self.inverse_dynamics(q, qd, np.zeros_like(q), f_tip)
        return np.linalg.solve(self.mass_matrix(q), np.asarray(tau, float) - h)

    def _viscous(self):
        return np.diag([float(link.viscous) for link in self.robot.links])

    def inverse_dynamics_derivatives(self, q, qd, qdd):
        """[dtau/dq dtau/dqd]: computeRNEADerivatives (with armature), plus the viscous friction
        on the diagonal of dtau/dqd (Coulomb friction's derivative is 0 away from qd = 0)."""
        q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
        dq, dv, _ = self.pin.computeRNEADerivatives(self.model, self.data, q, qd, qdd)
        return np.hstack([dq, dv + self._viscous()])

    def forward_dynamics_derivatives(self, q, qd, tau):
        """[dqdd/dq dqdd/dqd dqdd/dtau]: computeABADerivatives at tau - F(qd), with -M^-1 diag(Fv)
        added to dqdd/dqd for the viscous friction."""
        q, qd, tau = (np.asarray(x, float) for x in (q, qd, tau))
        self.pin.computeABADerivatives(self.model, self.data, q, qd, tau - self.friction(qd))
        Minv = np.triu(self.data.Minv) + np.triu(self.data.Minv, 1).T
        return np.hstack([self.data.ddq_dq, self.data.ddq_dv - Minv @ self._viscous(), Minv])

    def centrifugal_c(self, q):
        """Column j: V(q, e_j) (Craig 6.8)."""
        n = len(q)
        return np.column_stack([self.coriolis_vector(q, np.eye(n)[j]) for j in range(n)])

    def coriolis_b(self, q):
        """Column (j, k), j < k: V(e_j + e_k) - V(e_j) - V(e_k), the coefficient of qd_j qd_k."""
        n = len(q)
        e = np.eye(n)
        return np.column_stack([self.coriolis_vector(q, e[j] + e[k]) - self.coriolis_vector(q, e[j])
                                - self.coriolis_vector(q, e[k]) for j in range(n) for k in range(j + 1, n)])

    def kinetic_energy(self, q, qd):
        """Pinocchio's kinetic energy plus the rotor's 1/2 Ia qd^2 (its armature)."""
        qd = np.asarray(qd, float)
        T = self.pin.computeKineticEnergy(self.model, self.data, np.asarray(q, float), qd)
        return np.array([T + 0.5 * float(np.sum(self.model.armature * qd**2))])

    def potential_energy(self, q):
        return np.array([self.pin.computePotentialEnergy(self.model, self.data, np.asarray(q, float))])

    def regressor(self, q, qd, qdd):
        return pinocchio_regressor(self.pin, self.model, self.data, q, qd, qdd)

    def base_regressor(self, q, qd, qdd):
        return self.regressor(q, qd, qdd)[:, list(self.base_columns)]

    # -- centroidal quantities --------------------------------------------------------------------
    def centre_of_mass(self, q):
        return self.pin.centerOfMass(self.model, self.data, np.asarray(q, float)).copy()

    def com_jacobian(self, q):
        return self.pin.jacobianCenterOfMass(self.model, self.data, np.asarray(q, float)).copy()

    def centroidal_momentum_matrix(self, q):
        """ccrba's A_G (linear momentum rows first, about the centre of mass, base-frame axes)."""
        q = np.asarray(q, float)
        return self.pin.ccrba(self.model, self.data, q, np.zeros(self.model.nv)).copy()

    # -- kinematics of the tool frame ------------------------------------------------------------
    def forward_kinematics(self, q):
        """The tool frame's placement (framesForwardKinematics, oMf)."""
        self.pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))
        return self.data.oMf[self.tool].homogeneous.copy()

    def link_poses(self, q):
        """The joint placements oMi stacked, 4n x 4 (Pinocchio's joint frames are symdyn's)."""
        self.pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        return np.vstack([self.data.oMi[j].homogeneous for j in range(1, self.model.njoints)])

    def jacobian(self, q):
        """computeFrameJacobian, LOCAL_WORLD_ALIGNED: linear rows first, base-frame axes."""
        return self.pin.computeFrameJacobian(self.model, self.data, np.asarray(q, float), self.tool,
                                             self.pin.LOCAL_WORLD_ALIGNED).copy()

    def tool_jacobian(self, q):
        """computeFrameJacobian, LOCAL: tool-frame axes."""
        return self.pin.computeFrameJacobian(self.model, self.data, np.asarray(q, float), self.tool, self.pin.LOCAL).copy()

    def tip_poses(self, q):
        """Every tip's placement oMf (`Robot.tips`, the tool first), stacked 4 ntips x 4."""
        self.pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))
        return np.vstack([self.data.oMf[self.model.getFrameId(f.name)].homogeneous for f in self.robot.tips])

    def tip_jacobians(self, q):
        """computeFrameJacobian, LOCAL, of every tip, stacked 6 ntips x n."""
        return np.vstack([self.pin.computeFrameJacobian(self.model, self.data, np.asarray(q, float),
                                                        self.model.getFrameId(f.name), self.pin.LOCAL)
                          for f in self.robot.tips])

    def jacobian_dot_qd(self, q, qd):
        """getFrameClassicalAcceleration at qdd = 0, LOCAL_WORLD_ALIGNED."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        self.pin.forwardKinematics(self.model, self.data, q, qd, np.zeros_like(q))
        self.pin.updateFramePlacements(self.model, self.data)
        return self.pin.getFrameClassicalAcceleration(self.model, self.data, self.tool, self.pin.LOCAL_WORLD_ALIGNED).vector.copy()

    def tolerance(self, name: str, q, rtol: float = 1e-12) -> float:
        """The relative tolerance of comparing `name` at q: `rtol`, or for the task-space terms
        1e-15 times the condition number of J M^-1 J^T when larger (round-off grows with it near
        singularities)."""
        if not name.startswith("task_"):
            return rtol
        J = self.jacobian(q)[self.task_rows]
        return max(rtol, 1e-15 * float(np.linalg.cond(J @ np.linalg.solve(self.mass_matrix(q), J.T))))

    def task_inertia(self, q):
        """Lambda = (J M^-1 J^T)^-1 in the task rows, numerically (crba with armature)."""
        J = self.jacobian(q)[self.task_rows]
        return np.linalg.inv(J @ np.linalg.solve(self.mass_matrix(q), J.T))

    def task_bias(self, q, qd):
        """mu + p = Lambda (J M^-1 h - Jdot qd), h = rnea(q, qd, 0) (with gravity, no friction)."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        h = self.pin.rnea(self.model, self.data, q, qd, np.zeros_like(q)).copy()
        J = self.jacobian(q)[self.task_rows]
        a = self.jacobian_dot_qd(q, qd)[self.task_rows]
        return self.task_inertia(q) @ (J @ np.linalg.solve(self.mass_matrix(q), h) - a)
