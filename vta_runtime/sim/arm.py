"""Arm kinematics: damped-least-squares inverse kinematics on MuJoCo Jacobians (mj_jacSite)."""
from __future__ import annotations

import mujoco
import numpy as np

from .scene import ARM_JOINTS


class ArmIK:
    """Position + 'hand points down' IK for one arm, optionally bending the waist.

    Works on a scratch MjData so the live simulation is never touched.
    """

    def __init__(self, model: mujoco.MjModel, side: str) -> None:
        self.m = model
        self.scratch = mujoco.MjData(model)
        self.side = side
        self.joints = [model.joint(f"{side}_{j}").id for j in ARM_JOINTS]
        self.waist = model.joint("waist").id
        self.site = model.site(f"{side}_grasp").id
        self.lo = np.array([model.jnt_range[j][0] for j in self.joints + [self.waist]])
        self.hi = np.array([model.jnt_range[j][1] for j in self.joints + [self.waist]])
        self.qadr = np.array([model.jnt_qposadr[j] for j in self.joints + [self.waist]])
        self.dadr = np.array([model.jnt_dofadr[j] for j in self.joints + [self.waist]])

    def solve(self, qpos: np.ndarray, target: np.ndarray, use_waist: bool = True,
              down: bool = True, seeds: list[np.ndarray] | None = None,
              iters: int = 150) -> tuple[np.ndarray, float]:
        """Joint targets (6 arm joints + waist) that put the grasp site at `target` (world).

        Returns (q, position error in metres); the caller decides whether the error is acceptable.
        """
        m, d = self.m, self.scratch
        n = len(self.qadr) if use_waist else len(self.joints)
        base = qpos.copy()
        best_q, best_err = None, np.inf
        cur = base[self.qadr].copy()
        seed_list = [cur]
        for s in seeds or []:
            seed_list.append(np.asarray(s, dtype=float))
        jacp = np.zeros((3, m.nv))
        jacr = np.zeros((3, m.nv))
        weights = np.ones(len(self.qadr))
        weights[-1] = 0.35  # bend the waist only when the arm alone cannot reach
        for seed in seed_list:
            q = np.clip(seed.copy(), self.lo, self.hi)
            if not use_waist:
                q[-1] = base[self.qadr[-1]]
            for _ in range(iters):
                d.qpos[:] = base
                d.qpos[self.qadr] = q
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                pos = d.site_xpos[self.site]
                ep = target - pos
                rows = [ep]
                mujoco.mj_jacSite(m, d, jacp, jacr, self.site)
                jac = [jacp[:, self.dadr[:n]]]
                if down:
                    zaxis = d.site_xmat[self.site].reshape(3, 3)[:, 2]
                    er = np.cross(zaxis, np.array([0.0, 0.0, 1.0]))
                    rows.append(0.3 * er)
                    jac.append(0.3 * jacr[:, self.dadr[:n]])
                e = np.concatenate(rows)
                J = np.vstack(jac) * weights[:n]
                if np.linalg.norm(ep) < 0.003 and np.linalg.norm(e[3:]) < 0.01:
                    break
                lam = 0.05
                dq = J.T @ np.linalg.solve(J @ J.T + lam * lam * np.eye(J.shape[0]), e)
                dq *= weights[:n]
                step = np.linalg.norm(dq)
                if step > 0.3:
                    dq *= 0.3 / step
                q[:n] = np.clip(q[:n] + dq, self.lo[:n], self.hi[:n])
            d.qpos[:] = base
            d.qpos[self.qadr] = q
            mujoco.mj_kinematics(m, d)
            err = float(np.linalg.norm(target - d.site_xpos[self.site]))
            if down:
                tilt = 1.0 - d.site_xmat[self.site].reshape(3, 3)[2, 2]
                err += 0.2 * tilt  # an unreachable orientation counts as error too
            if err < best_err:
                best_q, best_err = q.copy(), err
            if err < 0.01:
                break
        return best_q, best_err

    def site_position(self, qpos: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Forward kinematics of the grasp site for joint values q (arm + waist)."""
        d = self.scratch
        d.qpos[:] = qpos
        d.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.m, d)
        return d.site_xpos[self.site].copy()
