"""Every law of the Rust registry as a Python class: the class list, the output classes from the
declared terms, steps on the Solea path, agreement with the Rust law, pickling, and the stub."""

import math
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List

import pytest

import cybercar

DT = 1e-3  # the simulator's default control period (1 kHz), s

# Soysal's AGV laws with a plain design (as in test_control.py).
AGV = dict(
    g=[[1.0, 0.0, 0.0], [0.0, 1.0, 2.0]],
    b=[[0.5, 0.5], [1.5, -1.5], [0.0, 0.0]],
    d=[2.0, 4.0],
    rho=[0.1, 0.2],
    period=0.001,
    u_max=[10.0, 10.0],
)


@pytest.fixture(scope="module")
def traj() -> cybercar.Trajectory:
    return cybercar.plan(cybercar.example_waypoints("solea"))


def make(cls: type) -> Any:
    return cls(**AGV) if cls.VEHICLE == "agv" else cls()


def step_args(ctrl: Any, traj: cybercar.Trajectory, t: float, dx: float, dy: float, dth: float) -> List[Any]:
    """The arguments of `ctrl.step` at time t s for a car displaced by (dx, dy) m and dth rad from
    the reference, moving at the reference's speed and steering angle; for the AGV, a reference
    state and a state off it."""
    if ctrl.VEHICLE == "agv":
        ref, x = [1.0, 0.2, 0.1], [0.95 + dx, dy, dth]
        return [ref, x] if ctrl.READS == "agv_reference" else [ref, x, [0.3, 0.0], [0.1, 0.0]]
    r = traj.at(t)
    x, y, th = r.x + dx, r.y + dy, r.theta + dth
    pose = [x, y, th, r.v, r.steering]
    if ctrl.READS == "reference":
        return [r, *pose, DT]
    if ctrl.READS == "foot_point":
        px, py = ctrl.tracked_point(x, y, th)
        return [r, traj.closest_point(px, py), *pose, DT]
    if ctrl.READS == "goal":
        foot = traj.closest_point(x, y)
        goal = traj.point_at(foot.s + ctrl.goal_distance(r.v))  # as the simulator's loop
        return [r, foot, goal, *pose, DT]
    assert ctrl.READS == "control_point"
    la = ctrl.look_ahead
    p = traj.closest_point(x + la * math.cos(th), y + la * math.sin(th))
    return [p, *pose, r.accel_long, DT]


def test_the_classes_are_the_registrys_laws() -> None:
    # The registry's laws but the cascade (it reads the planned trajectory inside the simulator).
    assert list(cybercar.LAWS) == [
        "tracking-smc", "path-following-smc", "polar-smc", "pure-pursuit", "stanley",
        "kanayama", "lqr", "cmsmc", "switching-smc",
    ]
    names = [c.__name__ for c in cybercar.LAWS.values()]
    assert names == [
        "TrackingSmc", "PathFollowingSmc", "PolarSmc", "PurePursuit", "Stanley",
        "Kanayama", "Lqr", "Cmsmc", "SwitchingSmc",
    ]
    for kind, cls in cybercar.LAWS.items():
        assert cls.KIND == kind
        assert getattr(cybercar, cls.__name__) is cls
        assert getattr(cybercar, cls.Output.__name__) is cls.Output
        assert issubclass(cls.Output, cybercar.LawOutput)
    # Laws sharing an output type share its class.
    assert cybercar.Cmsmc.Output is cybercar.SwitchingSmc.Output is cybercar.CmsmcOutput
    assert cybercar.TrackingSmc.Output is cybercar.TrackingOutput


@pytest.mark.parametrize("cls", list(cybercar.LAWS.values()), ids=lambda c: c.__name__)
def test_output_attributes_are_the_declared_terms(cls: type, traj: cybercar.Trajectory) -> None:
    ctrl = make(cls)
    out = ctrl.step(*step_args(ctrl, traj, 12.0, 0.2, -0.1, 0.05))
    assert type(out) is cls.Output
    names = [n for n, _ in cls.Output.TERMS]
    assert len(names) == len(set(names)) and len(names) == len(out.values)
    d = out.to_dict()
    assert list(d) == names
    for (name, unit), v in zip(cls.Output.TERMS, out.values):
        got = getattr(out, name)
        assert d[name] == got
        if unit == "flag":
            assert type(got) is bool and v in (0.0, 1.0) and got == (v == 1.0)
        else:
            assert type(got) is float and got == v
    r = repr(out)
    assert r.startswith(cls.Output.__name__ + "(") and all(f"{n}=" in r for n in names)
    # The terms are the attributes: nothing else but the aliases of the old attribute names.
    props = {k for k, v in vars(cls.Output).items() if isinstance(v, property)}
    assert props == set(names) | {a for a, _ in cls.Output.ALIASES}


def test_old_attribute_names_alias_the_terms(traj: cybercar.Trajectory) -> None:
    ctrl = cybercar.PathFollowingSmc(look_ahead=1.5)
    out = ctrl.step(*step_args(ctrl, traj, 12.0, 0.0, 0.3, 0.0))
    assert out.ye == out.ye_control_point and out.ye != 0.0
    agv = cybercar.Cmsmc(**AGV).step([1.0, 0.2, 0.1], [0.95, 0.0, 0.0])
    assert agv.eps == (agv.eps_v, agv.eps_phi)
    assert agv.u == (agv.u_right, agv.u_left)
    assert agv.u_switching == (agv.u_sw_right, agv.u_sw_left)
    assert agv.u_equivalent == (agv.u_eq_right, agv.u_eq_left)


@pytest.mark.parametrize("cls", [c for c in cybercar.LAWS.values() if c.VEHICLE == "car"], ids=lambda c: c.__name__)
def test_car_laws_give_finite_commands_within_limits_on_the_solea_path(cls: type, traj: cybercar.Trajectory) -> None:
    ctrl = cls()
    limits = ctrl.config["limits"]
    for t in [0.5, 5.0, 12.0, 20.0, 30.0, 0.9 * traj.duration]:
        for dx, dy, dth in [(0.0, 0.0, 0.0), (0.3, -0.4, 0.1), (-0.5, 0.5, -0.2)]:
            out = ctrl.step(*step_args(ctrl, traj, t, dx, dy, dth))
            assert all(math.isfinite(v) for v in out.values), (t, out)
            assert abs(out.steering) <= limits["steering_max"]
            if hasattr(out, "speed"):
                assert limits["speed_min"] <= out.speed <= limits["speed_max"]


def test_kanayama_is_the_rust_law_at_a_hand_made_input() -> None:
    ctrl = cybercar.Kanayama()
    c = ctrl.config
    ref = cybercar.RefSample(x=1.0, y=2.0, theta=0.3, v=1.5, w=0.1, curvature=0.1 / 1.5, accel_long=0.2)
    x, y, th, v = 0.95, 2.02, 0.28, 1.4
    out = ctrl.step(ref, x, y, th, v, 0.0, DT)
    dx, dy = ref.x - x, ref.y - y
    xe = math.cos(th) * dx + math.sin(th) * dy
    ye = -math.sin(th) * dx + math.cos(th) * dy
    te = ref.theta - th
    # rel 1e-12: the same f64 operations in another order (rounding ~1e-16), with margin.
    assert out.x_error == pytest.approx(xe, rel=1e-12)
    assert out.y_error == pytest.approx(ye, rel=1e-12)
    assert out.theta_error == pytest.approx(te, rel=1e-12)
    # Kanayama's v = v_d cos(theta_e) + K_x x_e, then the lead tau_ff dv_d/dt.
    speed_law = ref.v * math.cos(te) + c["k_x"] * xe
    assert out.speed_law == pytest.approx(speed_law, rel=1e-12)
    assert out.speed == pytest.approx(speed_law + c["speed_lag"] * ref.accel_long, rel=1e-12)
    w = ref.w + ref.v * (c["k_y"] * ye + c["k_theta"] * math.sin(te))
    assert out.turn_rate == pytest.approx(w, rel=1e-12)
    # Above twice the speed floor the law has its full weight: phi = atan(l w / v_m).
    assert out.law_weight == 1.0
    assert out.steering == pytest.approx(math.atan(c["wheelbase"] * w / v), rel=1e-12)
    assert out.limited is False


def test_stanley_tracks_the_rear_or_the_front_axle() -> None:
    # Default (`rear_axle_path`): the rear axle's closest point; else the front axle's.
    assert cybercar.Stanley().tracked_point(1.0, 2.0, 0.5) == (1.0, 2.0)
    ctrl = cybercar.Stanley(rear_axle_path=False)
    l = ctrl.config["wheelbase"]
    px, py = ctrl.tracked_point(1.0, 2.0, 0.5)
    # abs 1e-12: one sin/cos of an O(1) angle times 2 m, f64 rounding.
    assert (px, py) == pytest.approx((1.0 + l * math.cos(0.5), 2.0 + l * math.sin(0.5)), abs=1e-12)


def test_pure_pursuit_on_the_path_steers_its_chord(traj: cybercar.Trajectory) -> None:
    ctrl = cybercar.PurePursuit()
    r = traj.at(5.0)  # first straight
    foot = traj.closest_point(r.x, r.y)
    goal = traj.point_at(foot.s + ctrl.goal_distance(r.v))
    # abs 1e-9: the closest-point search and the arc-length inversion agree to ~1e-9 m.
    assert goal.s - foot.s == pytest.approx(ctrl.goal_distance(r.v), abs=1e-9)
    out = ctrl.step(r, foot, goal, r.x, r.y, r.theta, r.v, 0.0, DT)
    # On a straight with the car on it the goal lies dead ahead at the chord = the arc length:
    # sin(alpha) = 0, no steering (abs 1e-9: the same closest-point accuracy).
    assert out.chord == pytest.approx(ctrl.goal_distance(r.v), abs=1e-9)
    assert out.sin_alpha == pytest.approx(0.0, abs=1e-9) and out.steering == pytest.approx(0.0, abs=1e-9)


def test_lqr_refuses_a_period_its_gains_are_not_designed_for(traj: cybercar.Trajectory) -> None:
    ctrl = cybercar.Lqr()
    args = step_args(ctrl, traj, 5.0, 0.0, 0.1, 0.0)
    args[-1] = 2 * DT
    with pytest.raises(cybercar.ConfigError, match=r"designed for \(`period`\), 0.001 s, got 0.002"):
        ctrl.step(*args)


@pytest.mark.parametrize("cls", list(cybercar.LAWS.values()), ids=lambda c: c.__name__)
def test_a_law_pickles_with_its_memory(cls: type, traj: cybercar.Trajectory) -> None:
    kwargs: Dict[str, Any] = AGV if cls.VEHICLE == "agv" else {"limits": {"speed_max": 4.0}}
    ctrl = cls(**kwargs)
    for k in range(5):
        ctrl.step(*step_args(ctrl, traj, 10.0 + k * DT, 0.3, -0.2, 0.1))
    copy = pickle.loads(pickle.dumps(ctrl))
    assert type(copy) is cls and copy.config == ctrl.config
    assert copy.__getstate__() == ctrl.__getstate__()
    for k in range(5, 8):
        args = step_args(ctrl, traj, 10.0 + k * DT, 0.3, -0.2, 0.1)
        a, b = ctrl.step(*args), copy.step(*args)
        assert a == b and a.to_dict() == b.to_dict()
    out = ctrl.step(*step_args(ctrl, traj, 11.0, 0.1, 0.1, 0.0))
    again = pickle.loads(pickle.dumps(out))
    assert type(again) is type(out) and again == out and repr(again) == repr(out)


def test_a_stateful_laws_memory_is_what_the_next_step_reads(traj: cybercar.Trajectory) -> None:
    ctrl = cybercar.TrackingSmc()
    assert ctrl.__getstate__() == [0.0, 0.0]  # not started
    ctrl.reset(1.25)
    assert ctrl.__getstate__() == [1.25, 1.0] and ctrl.speed_command == 1.25
    with pytest.raises(cybercar.ConfigError, match="expected 2 values, got 1"):
        ctrl.__setstate__([1.0])


def test_an_output_is_built_from_its_term_values() -> None:
    cls = cybercar.KanayamaOutput
    values = [float(i) for i in range(len(cls.TERMS))]
    values[-1] = 1.0  # `limited`, a flag
    out = cls(values)
    assert out.x_error == 0.0 and out.speed == float(len(values) - 2) and out.limited is True
    with pytest.raises(cybercar.ConfigError, match="KanayamaOutput has 10 terms, got 2 values"):
        cls([1.0, 2.0])
    with pytest.raises(TypeError, match="LawOutput is the base"):
        cybercar.LawOutput([1.0])


def test_the_stub_section_is_generated_from_the_registry() -> None:
    script = Path(__file__).resolve().parents[1] / "scripts" / "gen_control_stub.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("cls", [c for c in cybercar.LAWS.values() if c.VEHICLE == "car"], ids=lambda c: c.__name__)
def test_a_class_steps_as_the_simulators_law(cls: type, traj: cybercar.Trajectory) -> None:
    """Fed the inputs the simulator's loop logged (every period of solea-a's first 20 s), the
    class gives the terms the loop logged on /controller, step after step (memory included)."""
    sc = cybercar.scenario("solea-a")
    sc["controller"] = {"kind": cls.KIND}
    sc["log_decimation"] = 1
    sc["duration_s"] = 20.0
    run = cybercar.simulate(sc)
    s = run.signals
    ctrl = cls()
    worst = 0.0
    for k, t in enumerate(run.time):
        x, y, th, v, phi = (float(s[f"state.{n}"][k]) for n in ("x", "y", "theta", "v", "steering"))
        r = traj.at(float(t))
        if cls.READS == "reference":
            args: List[Any] = [r, x, y, th, v, phi, DT]
        elif cls.READS == "foot_point":
            args = [r, traj.closest_point(*ctrl.tracked_point(x, y, th)), x, y, th, v, phi, DT]
        elif cls.READS == "goal":
            foot = traj.closest_point(x, y)
            args = [r, foot, traj.point_at(foot.s + ctrl.goal_distance(v)), x, y, th, v, phi, DT]
        else:
            la = ctrl.look_ahead
            p = traj.closest_point(x + la * math.cos(th), y + la * math.sin(th))
            args = [p, x, y, th, v, phi, r.accel_long, DT]
        out = ctrl.step(*args)
        for name, value in zip(out.to_dict(), out.values):
            worst = max(worst, abs(value - float(s["controller." + name][k])))
    # abs 1e-10: the loop hands the law the plant's trigonometry and tracks the closest point
    # incrementally, the class computes its own and searches the whole path: the same law to a
    # few ulps and the search's 1e-12 in u (input.rs, tracker.rs); measured at most 1.9e-12 over
    # all 143k periods of solea-a (pure pursuit's chord), 4.4e-13 through the tracking SMC's
    # speed integrator. A flag that differed would count 1.
    assert worst < 1e-10


def test_reverses_names_every_kind_and_a_forward_only_step_refuses_a_reverse_reference() -> None:
    assert cybercar.REVERSES["tracking-smc"] is True
    assert cybercar.REVERSES["polar-smc"] is False
    assert set(cybercar.REVERSES) >= set(cybercar.LAWS)
    reverse = cybercar.RefSample(v=-1.0, gear=-1)
    assert reverse.gear == -1
    with pytest.raises(cybercar.ConfigError, match="PolarSmc.step drives forwards"):
        cybercar.PolarSmc().step(reverse, 0.0, 0.0, 0.0, -1.0, 0.0, 0.001)
    with pytest.raises(cybercar.ConfigError, match="gear must be"):
        cybercar.RefSample(gear=0)
