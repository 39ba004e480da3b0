"""The harness's GNSS simulator, one epoch at a time from the truth of that instant.

`harness.gnss.simulate_raw` needs the whole flight. The random parts (receiver clock, unit
Gauss-Markov and white error processes of every satellite) depend only on the epoch times,
which a run of known length fixes in advance, so they are drawn up front from the same
generators; the geometry (light time, range rate, elevation, channel tracking) is computed at
each epoch from the truth the aircraft reports. The raw channels equal `simulate_raw`'s and the
receiver PVT equals `pvt_from_raw`'s on the same truth (tests/python/test_system_cosim.py).
"""

from __future__ import annotations

import numpy as np

from harness.geodesy import ecef_to_geodetic, elevation_azimuth
from harness.gnss import GnssConfig, nominal_constellation
from harness.gnss.antenna import antenna_states
from harness.gnss.channels import satellite_limit
from harness.gnss.clock import simulate_clock
from harness.gnss.constants import N_CHANNELS
from harness.gnss.errors import gauss_markov, iono_obliquity, tropo_mapping
from harness.gnss.least_squares import FixStatus, LsqFix, solve_fix
from harness.gnss.light_time import range_rate, solve_light_time
from harness.gnss.measurements import gnss_epoch_indices, spawn_generators
from harness.gnss.truth_input import TruthArrays


class _Tracker:
    """`assign_channels`, one epoch at a time (the previous epoch's channels kept)."""

    def __init__(self) -> None:
        self.previous = np.full(N_CHANNELS, -1, dtype=np.int64)

    def assign(self, t: float, el: np.ndarray, mask: float, schedule: tuple) -> np.ndarray:
        order = np.argsort(-el, kind="stable")
        chosen = order[el[order] >= mask]
        limit = satellite_limit(t, schedule)
        if limit is not None:
            chosen = chosen[: max(limit, 0)]
        chosen = chosen[:N_CHANNELS]
        current = np.where(np.isin(self.previous, chosen), self.previous, -1)
        free = iter(np.flatnonzero(current < 0))
        for sat in chosen[~np.isin(chosen, current)]:
            current[next(free)] = sat
        self.previous = current
        return current


class GnssStream:
    """Raw measurements and receiver PVT of a run of `n_steps` intervals of `dt`.

    Args:
        config: the GNSS settings (schedule, errors, clock, lever arm, interval).
        seed: the seed `simulate_gnss` would be given.
        n_steps: number of IMU intervals of the run (epochs at steps `self.index`).
        dt: the IMU interval (s).
    """

    def __init__(self, config: GnssConfig, seed: int, n_steps: int, dt: float) -> None:
        self.config = config
        self.constellation = nominal_constellation()
        t_all = np.arange(n_steps + 1) * dt  # the Trajectory's epoch times
        self.index = gnss_epoch_indices(t_all, config.interval)
        self.t = t_all[self.index]
        rng_clock, r_iono, r_tropo, r_mp, r_pr, r_prr = spawn_generators(seed, 6)
        self.clock_bias, self.clock_drift = simulate_clock(self.t, config.clock, rng_clock)
        m, n, e = self.t.size, self.constellation.size, config.errors
        self._iono = gauss_markov(self.t, e.iono_tau, n, r_iono) if e.iono else None
        self._tropo = gauss_markov(self.t, e.tropo_tau, n, r_tropo) if e.tropo else None
        self._mp = gauss_markov(self.t, e.multipath_tau, n, r_mp) if e.multipath else None
        self._pr = r_pr.standard_normal((m, n)) if e.pr_noise else None
        self._prr = r_prr.standard_normal((m, n)) if e.prr_noise else None
        self._epoch_of_step = {int(i): j for j, i in enumerate(self.index)}
        self._tracker = _Tracker()
        self._last_fix = LsqFix(FixStatus.TOO_FEW_SATELLITES, 0)
        self.fix_count = 0

    def epoch_at(self, step: int) -> int | None:
        """The epoch number (0-based) measured at truth epoch `step`, None if there is none."""
        return self._epoch_of_step.get(step)

    def _errors(self, j: int, el: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`simulate_errors` row j: the same terms added in the same order."""
        e = self.config.errors
        pr, prr = np.zeros(el.shape), np.zeros(el.shape)
        if self._iono is not None:
            pr += e.iono_zenith_sd * iono_obliquity(el) * self._iono[j]
        if self._tropo is not None:
            pr += e.tropo_zenith_sd * tropo_mapping(el) * self._tropo[j]
        if self._mp is not None:
            pr += e.multipath_sigma(el) * self._mp[j]
        if self._pr is not None:
            pr += e.pr_noise_sd * self._pr[j]
        if self._prr is not None:
            prr += e.prr_noise_sd * self._prr[j]
        return pr, prr

    def measure(
        self,
        j: int,
        truth: dict,
        gyro_before: np.ndarray,
        gyro_after: np.ndarray,
        pvt: bool = True,
    ) -> dict:
        """Epoch j from the truth at its instant (keys lat, lon, alt, v_ned, euler) and the mean
        inertial rates of the IMU intervals before and after it: the FMU's `gnss_epoch` and
        `svK_*` values, and with `pvt` the receiver's `gps_*` PVT (held when the fix fails)."""
        c = self.config
        # antenna_states takes the epoch's rate as the mean of the two intervals around it
        window = TruthArrays(
            t=np.zeros(3),
            lat=np.full(3, truth["lat"]),
            lon=np.full(3, truth["lon"]),
            alt=np.full(3, truth["alt"]),
            v_ned=np.tile(truth["v_ned"], (3, 1)),
            euler=np.tile(truth["euler"], (3, 1)),
            gyro=np.vstack([gyro_before, gyro_after]),
        )
        r_ant, v_ant = antenna_states(window, np.array([1]), c.lever_arm)
        lat, lon, _ = ecef_to_geodetic(r_ant)
        t_gps = c.start_gps_seconds + self.t[j : j + 1]
        sol = solve_light_time(self.constellation, t_gps, r_ant)
        rate = range_rate(self.constellation, t_gps, r_ant, v_ant)
        el, _ = elevation_azimuth(r_ant, sol.sat_pos_rx, lat, lon)
        el = el[0]
        pr_err, prr_err = self._errors(j, el)
        sat = self._tracker.assign(
            float(self.t[j]), el, np.radians(c.elevation_mask_deg), c.schedule
        )
        valid = sat >= 0
        s = np.where(valid, sat, 0)
        pr = np.where(valid, sol.range[0, s] + self.clock_bias[j] + pr_err[s], 0.0)
        prr = np.where(valid, rate[0, s] + self.clock_drift[j] + prr_err[s], 0.0)
        pos = np.where(valid[:, None], sol.sat_pos[0, s], 0.0)
        vel = np.where(valid[:, None], sol.sat_vel[0, s], 0.0)
        out: dict = {"gnss_epoch": j + 1}
        for ch in range(N_CHANNELS):
            k = ch + 1
            out[f"sv{k}_valid"] = bool(valid[ch])
            out[f"sv{k}_prn"] = int(self.constellation.prn[s[ch]]) if valid[ch] else 0
            out[f"sv{k}_pr"] = float(pr[ch])
            out[f"sv{k}_prr"] = float(prr[ch])
            for i, axis in enumerate("xyz"):
                out[f"sv{k}_{axis}"] = float(pos[ch, i])
                out[f"sv{k}_v{axis}"] = float(vel[ch, i])
        if pvt:
            out.update(self._pvt(pos[valid], vel[valid], pr[valid], prr[valid]))
        return out

    def _pvt(self, pos: np.ndarray, vel: np.ndarray, pr: np.ndarray, prr: np.ndarray) -> dict:
        """`pvt_from_raw` for one epoch: solve from the last fix, hold it on a failure."""
        last = self._last_fix
        start = np.append(last.position, last.clock_bias) if last.valid else None
        fix = solve_fix(pos, vel, pr, prr, initial=start)
        if fix.valid:
            self.fix_count += 1
            self._last_fix = last = fix
        v = last.v_ned
        return {
            "gps_fix": self.fix_count,
            "gps_lat": float(np.degrees(last.lat)),
            "gps_lon": float(np.degrees(last.lon)),
            "gps_alt": float(last.alt),
            "gps_vn": float(v[0]),
            "gps_ve": float(v[1]),
            "gps_vd": float(v[2]),
        }
