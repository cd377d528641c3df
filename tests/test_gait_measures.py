"""The standard gait measures (issue 45): duty factor and swing clearance per foot, slip while
loaded, mechanical cost of transport, from named channels; every result folder's report shows them."""

import json

import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import results, runs
from mjxgait.sim import channels, measures

T, DT, FEET = 200, 0.01, ("rf", "lf", "rh", "lh")
TRAVEL = 0.2  # m over the walk


def _walk(lift_m: float, planted: bool):
    """A hand-made trot of 4 feet over T frames: the torso moves TRAVEL along x at constant speed;
    diagonal pairs swap every 25 frames. A swinging foot rises ``lift_m`` (a sine arch). A planted
    foot stays where it landed while loaded; otherwise (a shuffle) it slides along with the torso."""
    t = np.arange(T + 1)
    torso = np.stack([TRAVEL * t / T, np.zeros_like(t, float), np.full(T + 1, 0.3)], -1)
    phase = (t // 25) % 2
    swing = np.stack([phase == 0, phase == 1, phase == 1, phase == 0], -1)  # (T + 1, 4)
    swing[0] = False  # the walk starts on four feet
    foot = np.zeros((T + 1, 4, 3))
    for f in range(4):
        x = torso[0, 0]
        for i in range(T + 1):
            if swing[i, f] or not planted:
                x = torso[i, 0]  # the foot moves with the body (in the air, or sliding)
            foot[i, f, 0] = x
        arch = np.sin(np.pi * ((t % 25) + 1) / 26)
        foot[:, f, 2] = 0.02 + np.where(swing[:, f], lift_m * arch, 0.0)
    power = np.full(T + 1, 3.0)  # W
    loaded = ~swing | (foot[:, :, 2] - 0.02 < 3e-4)  # a foot within 0.3 mm of the floor still touches it
    return foot, loaded, torso, power


def _stats(lift_m, planted):
    foot, loaded, torso, power = _walk(lift_m, planted)
    s = measures.gait_stats(jnp.asarray(foot), jnp.asarray(loaded), jnp.asarray(torso), jnp.asarray(power),
                            mass=2.0, gravity=9.81, dt=DT)
    return {k: np.asarray(v) for k, v in s.items()}


def test_a_hand_made_shuffle_reads_as_a_shuffle():
    """0.5 mm of lift and feet that slide while loaded: clearance < 2 mm, slip > 50 % of travel."""
    s = _stats(lift_m=0.0005, planted=False)
    assert np.all(s["swing_clearance_m"] < 0.002)
    assert np.all(s["slip_fraction"] > 0.5)
    assert s["travel_m"] == pytest.approx(TRAVEL)
    assert np.all(s["duty_factor"] > 0.6)  # the hovering foot touches the floor at each end of its arch


def test_a_planted_stepping_gait_reads_as_walking():
    s = _stats(lift_m=0.03, planted=True)
    np.testing.assert_allclose(s["swing_clearance_m"], 0.03, atol=0.002)  # the arch's peak
    np.testing.assert_allclose(s["slip_m"], 0.0, atol=1e-9)  # a planted foot does not move
    np.testing.assert_allclose(s["duty_factor"], 0.5, atol=0.03)
    # cost of transport: 3 W for T * DT = 2 s over 2 kg * 9.81 m/s^2 * 0.2 m
    assert float(s["cost_of_transport"]) == pytest.approx(3.0 * T * DT / (2.0 * 9.81 * TRAVEL), rel=1e-5)


def _folder(tmp_path, walk):
    """A finished result folder written by hand (no physics): what `report` reads."""
    results.atomic_write(tmp_path / "config.toml", results.to_toml(
        {"experiment": "hand_made_shuffle", "seeds": 1, "key": 0, "iterations": 2, "config": {"robot": "none"},
         "provenance": {"device": "cpu", "commit": "none"}}))
    np.savez(tmp_path / "history.npz", best=np.array([[-1.0, 1.0]]), evaluations=np.array([[4, 8]]))
    best = {"experiment": "hand_made_shuffle", "fitness": 1.0, "fitness_label": "forward speed (cm/s)",
            "fitness_unit": "cm/s", "seed": 0, "seeds": 1, "best_valid": True, "params": {"a": 0.5},
            "units": {"a": ""}, "bounds": {"a": [0.0, 1.0]}, "search_vector": [0.5], "walk": walk}
    (tmp_path / "best.json").write_text(json.dumps(best))
    (tmp_path / "summary.json").write_text(json.dumps({"best_fitness": 1.0}))
    return tmp_path


def test_report_shows_the_gait_measures_of_a_shuffle(tmp_path):
    s = _stats(lift_m=0.0005, planted=False)
    packed = np.concatenate([np.ravel(s[k]) for k in measures.GAIT_FIELDS])
    gait = measures.unpack_gait(packed, FEET)
    walk = {label: {"duration_s": d, "fallen": False, "fall_time_s": d, "unstable": False, "max_tilt_deg": 3.0,
                    "min_height_m": 0.29, "gait": gait} for label, d in (("window", 2.0), ("rewalk", 4.0))}
    text = runs.report(_folder(tmp_path, walk))
    assert "| window | 2 s | no | 3.0 deg | 29.0 cm | 20.0 cm |" in text
    rows = [line for line in text.splitlines() if line.startswith("| rf |")]
    assert len(rows) == 2  # the window and the re-walk
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    assert float(cells[1]) > 0.6 and float(cells[2].split()[0]) < 2.0  # duty factor; clearance in mm
    assert float(cells[4].split()[0]) > 50  # slip, % of travel
    assert (tmp_path / "report.md").read_text() == text


@pytest.mark.slow  # compiles an MJX rollout
def test_the_gait_measure_reads_named_channels_on_both_backends():
    """The sensors of with_gait_sensors, recorded on MJX and native MuJoCo, give the same measures
    for a standing Aibo: duty factor 1, no swing, no slip, a small holding power."""
    robot = channels.with_gait_sensors(mg.robots.load("aibo_ers7"))
    assert robot.name == "aibo_ers7+gaitsensors" and channels.has_gait_sensors(robot)
    pose = jnp.asarray(robot.default_pose, jnp.float32)
    out = {}
    for backend in ("native", "mjx"):
        s = mg.sim.Simulator(robot, lambda p, t: pose + 0.0 * p[0], duration=0.3, backend=backend,
                             measures=(measures.gait_measure(robot),)).rollout(jnp.zeros((1, 1)))
        out[backend] = measures.unpack_gait(s.measures["gait"][0], robot.foot_geoms)
    for g in out.values():
        assert all(v == 1.0 for v in g["duty_factor"].values())
        assert all(v == 0.0 for v in g["swing_clearance_m"].values())
        assert all(v < 2e-3 for v in g["slip_m"].values()) and g["travel_m"] < 1e-3  # settling: ~1 mm
    np.testing.assert_allclose(list(out["mjx"]["slip_m"].values()), list(out["native"]["slip_m"].values()), atol=5e-4)
    with pytest.raises(ValueError, match="gait sensors"):
        measures.gait_measure(mg.robots.load("aibo_ers7"))


@pytest.mark.slow  # walks the stored best again (native, 10 s)
def test_report_walks_again_a_stored_folder_written_before_walk_checks(tmp_path):
    """A folder without best.json["walk"] (the stored rong2009 arms) is walked again from its config."""
    import pathlib
    import shutil

    stored = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "rong2009" / "eq7"
    folder = tmp_path / "eq7"
    shutil.copytree(stored, folder)
    assert "walk" not in json.loads((folder / "best.json").read_text())
    text = runs.report(folder)
    assert "| rewalk | 10 s | no |" in text and "| rf_paw |" in text
