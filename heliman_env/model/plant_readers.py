"""The plant's readers: every force, deflection, state and invariant of the batched plant under its physical
name, per env, in SI units (views of `Plant`'s arrays where they can be; model/plant.py mixes them in)."""

from __future__ import annotations

import numpy as np

from . import layout as L
from . import readout as R


class PlantReaders:
    """Readers of `Plant`'s arrays (state, params, tire_props, outputs, readout): see model/plant.py."""

    state: np.ndarray
    params: np.ndarray
    tire_props: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    readout: np.ndarray
    num_envs: int
    num_tires: int

    # ---------------------------------------------------------------- readers (views, SI)
    @property
    def time(self) -> np.ndarray:
        return self.state[:, L.S_TIME]

    @property
    def q(self) -> np.ndarray:
        """(N, 4): x, y (c.m., deck frame, m), heading psi, castor angle gamma (rad)."""
        return self.state[:, L.Y_X : L.Y_GAMMA + 1]

    @property
    def qd(self) -> np.ndarray:
        """(N, 4): x', y' (m/s), psi', gamma' (rad/s)."""
        return self.state[:, L.Y_XD : L.Y_GAMMAD + 1]

    @property
    def qdd(self) -> np.ndarray:
        """(N, 4): generalised accelerations at the end of the last step."""
        return self.outputs[:, L.O_QDD_X : L.O_QDD_GAMMA + 1]

    @property
    def claw_position(self) -> np.ndarray:
        """(N, 2): RSD claw position, deck frame, m."""
        return self.state[:, L.Y_CLAW_X : L.Y_CLAW_Y + 1]

    @property
    def claw_velocity(self) -> np.ndarray:
        """(N, 2): RSD claw velocity, deck frame, m/s (after float, limits and yield)."""
        return self.outputs[:, L.O_CLAW_VX : L.O_CLAW_VY + 1]

    @property
    def probe_position(self) -> np.ndarray:
        """(N, 2): main probe position, deck frame, m (at the last step, reset or update_outputs)."""
        return self.readout[:, R.PROBE_X : R.PROBE_Y + 1]

    @property
    def probe_force(self) -> np.ndarray:
        """(N, 2): probe force on the helicopter, deck frame, N."""
        return self.outputs[:, L.O_PROBE_FX : L.O_PROBE_FY + 1]

    @property
    def probe_force_helicopter(self) -> np.ndarray:
        """(N, 2): probe force on the helicopter, helicopter frame, N."""
        return self.outputs[:, L.O_PROBE_FX_H : L.O_PROBE_FY_H + 1]

    @property
    def probe_deflection(self) -> np.ndarray:
        """(N, 2): R_RSD - R_P, deck frame, m."""
        return self.outputs[:, L.O_PROBE_DX : L.O_PROBE_DY + 1]

    @property
    def joint_reaction(self) -> np.ndarray:
        """(N, 2): castor joint reaction F_B on the helicopter, deck frame, N."""
        return self.outputs[:, L.O_JOINT_FX : L.O_JOINT_FY + 1]

    @property
    def joint_moment(self) -> np.ndarray:
        """(N,): castor joint moment M_B on the helicopter, N m (friction, damping or lock)."""
        return self.outputs[:, L.O_JOINT_MOMENT]

    @property
    def lock_side_load(self) -> np.ndarray:
        """(N,): side load the lock carries, referred to the tail tires, N (0 when free)."""
        return self.outputs[:, L.O_LOCK_SIDE_LOAD]

    @property
    def drag_force(self) -> np.ndarray:
        """(N, 2): drag, helicopter frame (x, y components), N."""
        return self.outputs[:, L.O_DRAG_X_H : L.O_DRAG_Y_H + 1]

    @property
    def tail_probe_force(self) -> np.ndarray:
        """(N,): tail probe lateral force, deck y, N."""
        return self.outputs[:, L.O_TAIL_PROBE_FY]

    def _tire(self, field: int) -> np.ndarray:
        cols = L.O_TIRE0 + np.arange(self.num_tires) * L.TO_STRIDE + field
        return self.outputs[:, cols]

    @property
    def tire_normal_load(self) -> np.ndarray:
        """(N, tires): vertical load per tire, N."""
        return self._tire(L.TO_FZ)

    @property
    def tire_longitudinal_force(self) -> np.ndarray:
        """(N, tires): rolling resistance (with its side-load term when selected) on the hub, tire frame x, N."""
        return self._tire(L.TO_FX)

    @property
    def tire_rolling_deflection(self) -> np.ndarray:
        """(N, tires): pre-rolling deflection z of the rolling resistance, m (tire.rolling_deflection_rate)."""
        return self._tire(L.TO_Z)

    @property
    def tire_lateral_force(self) -> np.ndarray:
        """(N, tires): lateral force on the hub, tire frame y, N (Eq 31)."""
        return self._tire(L.TO_FY)

    @property
    def tire_lateral_deflection(self) -> np.ndarray:
        """(N, tires): lateral deflection d, m (contact patch relative to the hub, tire frame)."""
        return self._tire(L.TO_D)

    @property
    def tire_slip_angle(self) -> np.ndarray:
        """(N, tires): slip angle atan2(v, |u|) of each hub, rad; 0 while the hub moves slower than 1 mm/s
        (tire.SLIP_REPORT_MIN_SPEED: undefined at rest)."""
        return self._tire(L.TO_SLIP)

    @property
    def tire_sliding(self) -> np.ndarray:
        """(N, tires): True where the tire is at its friction limit (Eq 30)."""
        return self._tire(L.TO_SLIDING) > 0.5

    @property
    def tire_side_force_ratio(self) -> np.ndarray:
        """(N, tires): |F_y| / (mu F_z), 1 at sliding."""
        return np.abs(self.tire_lateral_force) / (self.params[:, [L.P_MU]] * self.tire_normal_load)

    @property
    def selected_castor_mode(self) -> np.ndarray:
        """(N,): the castor mode input (0 free, k >= 1 lock angle k-1), applied at the next step."""
        return self.inputs[:, L.U_CASTOR_MODE].astype(int)

    @property
    def lock_angle_count(self) -> np.ndarray:
        """(N,): number of lock angles of each env's aircraft (castor modes are 0 .. this)."""
        return self.params[:, L.P_N_LOCKS].astype(int)

    @property
    def rsd_max_force(self) -> np.ndarray:
        """(N,): the RSD's force limit, N."""
        return self.params[:, L.P_RSD_FORCE_MAX]

    @property
    def rsd_max_speed(self) -> np.ndarray:
        """(N, 2): the RSD's fore-aft and lateral speed limits, m/s."""
        return self.params[:, [L.P_RSD_VMAX_X, L.P_RSD_VMAX_Y]]

    @property
    def rsd_travel(self) -> np.ndarray:
        """(N, 2, 2): the RSD claw's travel, [[x_min, x_max], [y_min, y_max]], deck frame, m."""
        return self.params[:, [L.P_RSD_X_MIN, L.P_RSD_X_MAX, L.P_RSD_Y_MIN, L.P_RSD_Y_MAX]].reshape(-1, 2, 2)

    @property
    def tire_properties(self) -> dict[str, np.ndarray]:
        """(N, tires) arrays of the derived Smiley-Horne properties at the current loads: vertical_load (N),
        vertical_deflection (m), lateral_stiffness (N/m), unyawed_relaxation_length (m),
        yawed_relaxation_length (m), cornering_power (N/rad)."""
        tp = self.tire_props[:, : self.num_tires]
        return {"vertical_load": tp[..., L.T_LOAD].copy(), "vertical_deflection": tp[..., L.T_DZ].copy(),
                "lateral_stiffness": tp[..., L.T_STIFFNESS].copy(), "unyawed_relaxation_length": tp[..., L.T_LU].copy(),
                "yawed_relaxation_length": tp[..., L.T_LY].copy(), "cornering_power": tp[..., L.T_CORNERING].copy()}

    @property
    def finite(self) -> np.ndarray:
        """(N,): True where the integrated state is finite (at the last step, reset or update_outputs)."""
        return self.readout[:, R.FINITE] > 0.5

    @property
    def clearance(self) -> np.ndarray:
        """(N,): signed clearance of the folded outline to the deck edges and the hangar, m (geometry.py)."""
        return self.readout[:, R.CLEARANCE]

    @property
    def castor_mode(self) -> np.ndarray:
        """(N,): 0 free, k >= 1 lock angle k-1 selected."""
        return self.state[:, L.S_MODE].astype(int)

    @property
    def castor_locked(self) -> np.ndarray:
        """(N,): True where the lock is engaged."""
        return self.state[:, L.S_LOCK_ENGAGED] > 0.5

    @property
    def float_engaged(self) -> np.ndarray:
        return self.inputs[:, L.U_FLOAT] > 0.5

    @property
    def force_limited(self) -> np.ndarray:
        """(N,): True if the RSD force limit acted during the last step."""
        return self.outputs[:, L.O_FORCE_LIMITED] > 0.5

    @property
    def travel_limit_hit(self) -> np.ndarray:
        """(N,): True if the claw was stopped at a travel limit during the last step."""
        return (self.outputs[:, L.O_TRAVEL_HIT_X] > 0.5) | (self.outputs[:, L.O_TRAVEL_HIT_Y] > 0.5)

    @property
    def lock_overload(self) -> np.ndarray:
        return self.outputs[:, L.O_LOCK_OVERLOAD] > 0.5

    @property
    def deck_attitude(self) -> np.ndarray:
        """(N, 2): deck roll and pitch, rad."""
        return self.outputs[:, L.O_ROLL : L.O_PITCH + 1]

    # ---------------------------------------------------------------- energy (invariant checks)
    def _castor_kinematics(self) -> tuple[np.ndarray, ...]:
        """Castor c.m. position and velocity (deck frame) and its absolute yaw rate, per env."""
        p, x = self.params, self.state
        h, g = x[:, L.Y_PSI], x[:, L.Y_GAMMA]
        psid, wc = x[:, L.Y_PSID], x[:, L.Y_PSID] + x[:, L.Y_GAMMAD]
        rbh_x = np.cos(h) * p[:, L.P_R_BH_X] - np.sin(h) * p[:, L.P_R_BH_Y]
        rbh_y = np.sin(h) * p[:, L.P_R_BH_X] + np.cos(h) * p[:, L.P_R_BH_Y]
        rbc_x = np.cos(h + g) * p[:, L.P_R_BC_X] - np.sin(h + g) * p[:, L.P_R_BC_Y]
        rbc_y = np.sin(h + g) * p[:, L.P_R_BC_X] + np.cos(h + g) * p[:, L.P_R_BC_Y]
        cx = x[:, L.Y_X] + rbh_x - rbc_x
        cy = x[:, L.Y_Y] + rbh_y - rbc_y
        vcx = x[:, L.Y_XD] - psid * rbh_y + wc * rbc_y
        vcy = x[:, L.Y_YD] + psid * rbh_x - wc * rbc_x
        return cx, cy, vcx, vcy, wc

    def kinetic_energy(self) -> np.ndarray:
        """(N,): kinetic energy of helicopter and castor, J."""
        p, x = self.params, self.state
        _, _, vcx, vcy, wc = self._castor_kinematics()
        speed2 = x[:, L.Y_XD] ** 2 + x[:, L.Y_YD] ** 2
        helicopter = p[:, L.P_MASS_H] * speed2 + p[:, L.P_INERTIA_H] * x[:, L.Y_PSID] ** 2
        castor = p[:, L.P_MASS_C] * (vcx**2 + vcy**2) + p[:, L.P_INERTIA_C] * wc**2
        return 0.5 * (helicopter + castor)

    def potential_energy(self) -> np.ndarray:
        """(N,): elastic energy of the tires (1/2 K_y d^2 laterally, 1/2 sigma_0 z^2 in the pre-rolling
        deflection of the rolling resistance) and of the probe spring, J.

        The probe term is exact for an isotropic probe (equal x and y values); the stiffness ellipse of
        Eq (35) is not derived from a potential."""
        from .probe import bilinear_spring_energy

        n = self.num_tires
        d = self.state[:, L.Y_TIRE_D : L.Y_TIRE_D + n]
        k = self.tire_props[:, :n, L.T_STIFFNESS]
        z = self.state[:, L.Y_TIRE_Z : L.Y_TIRE_Z + n]
        sigma0 = self.params[:, L.P_TIRE0 + np.arange(n) * L.TIRE_STRIDE + L.TIRE_RR_STIFFNESS]
        tires = 0.5 * np.sum(k * d * d + sigma0 * z * z, axis=1) * (self.params[:, L.P_ENABLE_TIRES] > 0.5)
        defl = self.claw_position - self.probe_position
        mag = np.hypot(defl[:, 0], defl[:, 1])
        p = self.params
        probe = np.array([bilinear_spring_energy(mag[i], p[i, L.P_PROBE_SOFT_X], p[i, L.P_PROBE_CLEAR_X],
                                                 p[i, L.P_PROBE_STIFF_X]) for i in range(self.num_envs)])
        return tires + probe * (p[:, L.P_ENABLE_PROBE] > 0.5)

    def momentum(self) -> np.ndarray:
        """(N, 3): linear momentum (x, y), kg m/s, and angular momentum about the deck origin, kg m^2/s."""
        p, x = self.params, self.state
        cx, cy, vcx, vcy, wc = self._castor_kinematics()
        mh, mc = p[:, L.P_MASS_H], p[:, L.P_MASS_C]
        px = mh * x[:, L.Y_XD] + mc * vcx
        py = mh * x[:, L.Y_YD] + mc * vcy
        lz = (p[:, L.P_INERTIA_H] * x[:, L.Y_PSID] + mh * (x[:, L.Y_X] * x[:, L.Y_YD] - x[:, L.Y_Y] * x[:, L.Y_XD])
              + p[:, L.P_INERTIA_C] * wc + mc * (cx * vcy - cy * vcx))
        return np.stack([px, py, lz], axis=1)
