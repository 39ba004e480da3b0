"""The L1 (E1) ionospheric delay measured from two frequencies of a satellite, smoothed with
their carriers, with the satellite group delay handled for the combination it amounts to.

Signals paired with GPS L1 C/A (1575.42 MHz): L2C (1227.60 MHz; u-blox sigId 3 L2 CL, else 4
L2 CM; RINEX C2L, C2S, C2X). With Galileo E1 (1575.42 MHz): E5b (1207.14 MHz; sigId 5/6,
RINEX C7I/C7Q/C7X) where tracked, else E5a (1176.45 MHz; sigId 3/4, RINEX C5I/C5Q/C5X). The
walk's receiver tracks GPS L1 C/A, L2 CL, L5 Q and Galileo E1 C, E5a Q, E6 B (no E5b), so
Galileo is paired with E5a. GPS L5 is not used: its inter-signal corrections are in CNAV
only.

With gamma = (f1 / f2)^2 (GPS: (77/60)^2 = 1.64694), a code P = rho + c dt_r - c dt_sv(f) + I_f
+ T and a carrier (metres, lambda phi) L = rho + c dt_r - c dt_sv + T - I_f + A (A constant
over an arc), I_f2 = gamma I_1:

    code delay     I_P = (P2 - P1) / (gamma - 1)        (GPS: 1 / (gamma - 1) = 1.5457)
    carrier delay  I_L = (L1 - L2) / (gamma - 1)        (= I_1 + a constant per arc)
    smoothed       I_S(k) = I_L(k) + mean_{j in arc, j <= k} (I_P(j) - I_L(j))

(the carrier's delay is levelled to the code over the arc so far: a Hatch filter with a window
as long as the arc, causal; the ionosphere has the same sign in both, so it does not diverge).

Satellite group delay. The broadcast clock (IS-GPS-200 20.3.3.3.3.1; Galileo ICD 5.1.4) is
that of the two-frequency ionosphere-free code combination: GPS L1/L2 P(Y); Galileo I/NAV
E1/E5b (F/NAV E1/E5a). A single-frequency user subtracts the group delay: dt_L1 = dt_sv - T_GD
(20.3.3.3.3.2), dt_L2 = dt_sv - gamma T_GD; Galileo dt_E1 = dt_sv(E1,E5x) - BGD(E1,E5x),
dt_E5x = dt_sv(E1,E5x) - gamma BGD(E1,E5x) (ICD 5.1.5). So P2 - P1 = (gamma - 1)(I_1 + c B)
and I_P = I_1 + c B, B = T_GD (GPS) or BGD(E1, E5x) of the pair used. The front end keeps the
single-frequency clock c dt_L1 it applies for Klobuchar and corrects with the delay itself:

    iono = I_S - c B,   pr_c = P1 + c (dt_sv - B_L1) - iono - T

with B_L1 the clock's own group delay (T_GD; BGD(E1,E5b) for the I/NAV clock). For GPS this
is P1 - I_S + c dt_sv: the ionosphere-free combination (P2 - gamma P1) / (1 - gamma) with the
broadcast clock and no T_GD (20.3.3.3.3.3); subtracting T_GD again would count it twice. For
Galileo E1/E5b it is the same with BGD(E1,E5b); for E1/E5a it is the E1/E5a combination with
the I/NAV clock less BGD(E1,E5b) plus BGD(E1,E5a), which is the F/NAV E1/E5a clock (both
single-frequency E1 clocks are the same, ICD 5.1.5).

What LNAV does not give: the inter-signal corrections of L1 C/A against L1 P(Y) and of L2C
against L2 P(Y) (ISC_L1C/A, ISC_L2C of IS-GPS-200 30.3.3.3.1.1, in CNAV only). The formula is
30.3.3.3.1.1.1's with ISC_L1C/A = 0 and L2C delayed as L2 P(Y) (ISC_L2C = (1 - gamma) T_GD):
what they differ by (a few tenths of a ns per satellite, times up to 2.5) stays in the ranges.
The receiver's own L1-L2 delay enters every dual-frequency range of a system alike (its clock
takes it), but not a Klobuchar one of the same system: with `auto`, the single-frequency
satellites of a system that mixes the two models get Klobuchar scaled to the epoch's
dual-frequency delays, with that term (`iono_scaling`; on the walk every satellite used has
both codes at every epoch, so nothing is scaled there).

Arcs (when the levelling starts again). The arc of a satellite goes on from its previous epoch
when all hold, else a new arc starts with this epoch:
  - both carriers valid with their half cycle resolved (u-blox trkStat bits 1, 2; RINEX: a
    phase present, LLI bit 1 clear), now and at the satellite's previous epoch;
  - that epoch at most `MAX_GAP_S` before;
  - no loss of lock on either signal: u-blox lock time not decreased and not shorter than the
    time since that epoch; RINEX LLI bit 0 clear;
  - the half-cycle subtraction flag (trkStat bit 3) of either signal unchanged;
  - the carrier delay moved by at most `SLIP_M` (a one-cycle slip moves it by lambda1 /
    (gamma - 1) = 0.29 m on L1, 0.38 m on L2; a simultaneous slip of one cycle on both, 0.08 m,
    is not caught by this test).
An epoch whose carriers are not usable gets the code delay alone (I_P) and ends the arc.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from harness.gnss.constants import C

#: Carrier frequencies (Hz): GPS L1 = Galileo E1, GPS L2, Galileo E5a and E5b.
F_L1 = 1575.42e6
F_L2 = 1227.60e6
F_E5A = 1176.45e6
F_E5B = 1207.14e6
#: Longest gap (s) an arc survives: four epochs missed at 4 Hz.
MAX_GAP_S = 1.0
#: Largest change (m) of the carrier delay between two epochs of one arc.
SLIP_M = 0.10
#: The models (`--iono`): dual where the second code is there, else Klobuchar (`auto`); dual
#: only (a satellite without it dropped); Klobuchar only.
MODES = ("auto", "dual", "klobuchar")


def gamma(f1: float, f2: float) -> float:
    """(f1 / f2)^2: the ionospheric delay at f2 over the one at f1."""
    return (f1 / f2) ** 2


@dataclass(frozen=True)
class Band:
    """A second frequency: its name, u-blox sigIds (preferred first), frequency (Hz)."""

    name: str
    signals: tuple[int, ...]
    frequency: float


L2C = Band("L2C", (3, 4), F_L2)
E5B = Band("E5b", (5, 6), F_E5B)
E5A = Band("E5a", (3, 4), F_E5A)
#: System -> its second frequencies, preferred first.
SECOND_BANDS = {"GPS": (L2C,), "Galileo": (E5B, E5A)}


def code_delay(p1: float, p2: float, g: float) -> float:
    """L1 delay (m) from the two codes: (P2 - P1) / (gamma - 1); it holds the satellite's
    group delay c B (see the module docstring)."""
    return (p2 - p1) / (g - 1.0)


def carrier_delay(phi1: float, phi2: float, f1: float, f2: float) -> float:
    """L1 delay (m) from the two carriers (cycles), up to a constant per arc:
    (lambda1 phi1 - lambda2 phi2) / (gamma - 1)."""
    return (C / f1 * phi1 - C / f2 * phi2) / (gamma(f1, f2) - 1.0)


def group_delay_term(eph, band: Band) -> float:
    """c B (m): what `code_delay` holds of the satellite's own delays, B = T_GD for GPS L1/L2,
    BGD(E1,E5b) or BGD(E1,E5a) for Galileo."""
    if eph.system == "GPS":
        return C * eph.sf1.tgd
    return C * (eph.w5.bgd_e1_e5b if band is E5B else eph.w5.bgd_e1_e5a)


@dataclass(frozen=True)
class CarrierPair:
    """What one epoch gives the smoother of one satellite: the time (s), the code delay (m),
    and the carriers' state (None where either carrier is unusable)."""

    tow: float
    code: float
    carrier: float | None = None
    locktimes: tuple[int, int] = (0, 0)
    sub_half: tuple[bool, bool] = (False, False)
    slip: bool = False


@dataclass
class _Arc:
    last: CarrierPair
    n: int
    offset_sum: float


@dataclass
class Smoother:
    """The arcs of every satellite (key: (system, PRN)) over a log, and why they restarted."""

    arcs: dict[tuple[str, int], _Arc] = field(default_factory=dict)
    restarts: dict[str, int] = field(default_factory=dict)

    def _restart(self, why: str) -> None:
        self.restarts[why] = self.restarts.get(why, 0) + 1

    def _continues(self, arc: _Arc | None, now: CarrierPair) -> bool:
        if arc is None:
            return False
        prev = arc.last
        if now.tow - prev.tow > MAX_GAP_S:
            self._restart("gap")
            return False
        dt_ms = 1000.0 * (now.tow - prev.tow)
        lost = now.slip or any(
            lock < before or (lock > 0 and lock < dt_ms)
            for lock, before in zip(now.locktimes, prev.locktimes, strict=True)
        )
        if lost:
            self._restart("loss of lock")
            return False
        if now.sub_half != prev.sub_half:
            self._restart("half cycle")
            return False
        if abs(now.carrier - prev.carrier) > SLIP_M:
            self._restart("carrier jump")
            return False
        return True

    def update(self, key: tuple[str, int], now: CarrierPair) -> tuple[float, int]:
        """The smoothed L1 delay (m) at `now` and the number of epochs in its arc (0: code
        delay alone, the carriers unusable)."""
        if now.carrier is None:
            if self.arcs.pop(key, None) is not None:
                self._restart("carrier unusable")
            return now.code, 0
        arc = self.arcs.get(key)
        if self._continues(arc, now):
            arc.n += 1
            arc.offset_sum += now.code - now.carrier
            arc.last = now
        else:
            arc = self.arcs[key] = _Arc(now, 1, now.code - now.carrier)
        return now.carrier + arc.offset_sum / arc.n, arc.n
