"""A position-only receiver on real data: the walk (`data/walk_0827`) with the velocity columns
of its RTKLIB solution removed, replayed through the real FMU (FMPy) with `gps_vel_valid` false,
against the same walk with the receiver's velocities."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.replay.cli import estimate_offset
from harness.replay.config import ConfigError, load_config
from harness.replay.run import run_replay
from harness.replay.score import score

WALK = Path(__file__).resolve().parents[2] / "data" / "walk_0827"


def strip_velocities(folder: Path) -> Path:
    """A copy of the walk whose fed solution has no velocity columns (the reference keeps them)."""
    for f in WALK.iterdir():
        (folder / f.name).symlink_to(f)
    lines = []
    for line in (WALK / "gnss_1730_sf.pos").read_text().splitlines():
        if line.startswith("%"):
            lines.append(line[: line.index("vn(m/s)")].rstrip())
        else:
            lines.append(" ".join(line.split()[:15]))
    (folder / "gnss_position_only.pos").write_text("\n".join(lines) + "\n")
    toml = (WALK / "replay.toml").read_text()
    fed = '[gnss]\nfile = "gnss_1730_sf.pos"'
    assert fed in toml
    (folder / "replay.toml").unlink()
    (folder / "replay.toml").write_text(
        toml.replace(fed, '[gnss]\nfile = "gnss_position_only.pos"')
    )
    return folder


@pytest.fixture(scope="module")
def runs(tmp_path_factory, fmu_path):
    folder = strip_velocities(tmp_path_factory.mktemp("walk_position_only"))
    both = {}
    for name, where in (("velocity", WALK), ("position only", folder)):
        r = run_replay(load_config(where), fmu_path)
        both[name] = (r, {k: v for k, (v, _) in score(r).figures.items()})
    return both


def test_the_fixes_are_fed_position_only(runs):
    r, _ = runs["position only"]
    assert not r.timeline.inputs.boolean["gps_vel_valid"][r.timeline.fix_step].any()
    # 3 scalars per fix fused after the alignment (6 with velocities), each fused or refused by
    # the gate: one fix fewer without velocities, whose first fix has none to align with.
    scalars = r.outputs["meas_accepted"][-1] + r.outputs["meas_rejected"][-1]
    r_vel, _ = runs["velocity"]
    scalars_vel = r_vel.outputs["meas_accepted"][-1] + r_vel.outputs["meas_rejected"][-1]
    assert scalars % 3 == 0 and scalars_vel % 6 == 0
    assert scalars / 3 == scalars_vel / 6 - 1


def test_a_position_only_walk_navigates_as_well_as_with_velocities(runs):
    """Measured (session 11): aligned 14.78 s against 14.53 s (one 4 Hz fix later: the first
    position-only fix has no velocity), outage end 5.95 m against 5.55 m, 0.0095 m against
    0.0094 m RMS outside the outages, 100 % inside 3 sigma in both."""
    _, vel = runs["velocity"]
    _, pos = runs["position only"]
    print({k: (round(vel[k], 4), round(pos[k], 4)) for k in vel})
    assert 0.0 < pos["aligned_at"] - vel["aligned_at"] <= 0.5
    assert pos["outside_h_rms"] < 0.02 and pos["outside_h_max"] < 0.05
    assert pos["inside_3sigma"] >= 0.98
    assert pos["outage_end_h_max"] < 1.5 * vel["outage_end_h_max"]


def test_what_needs_the_receivers_velocities_says_so(runs, tmp_path):
    folder = strip_velocities(tmp_path)
    with pytest.raises(ConfigError, match="--estimate-offset needs the receiver's velocities"):
        estimate_offset(load_config(folder))
