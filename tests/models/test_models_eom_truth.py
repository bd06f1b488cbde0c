"""3-D EOM (Rea Ch. 6) generic over backends, and the numpy truth dynamics with dispersions."""
import math
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE, REA_TWO_STAGE, STANDARD_GRAVITY, Dispersions, EARTH_REA,
                                SimplifiedAerodynamics, SmoothAtmosphere, SmoothTabularAerodynamics,
                                TabularAerodynamics, UsStandardAtmosphere1976, flight_quantities,
                                launch_initial_state, sensed_acceleration_g, translational_dynamics, truth_dynamics)
from ps_guidance.models.airdata import AltitudeWindProfile
from ps_guidance.models.attitude import normalize, quaternion_from_euler_zyx

VEHICLE = REA_SINGLE_STAGE_GUIDANCE.vehicle
ATM = UsStandardAtmosphere1976()
START = launch_initial_state(REA_SINGLE_STAGE_GUIDANCE.launch_site, EARTH_REA)


def climbing_state():
    """A state at ~12 km, 450 m/s, pitched over, with a few degrees of angle of attack and sideslip."""
    up = START.position / np.linalg.norm(START.position)
    east = np.array([0.0, 1.0, 0.0])
    r = (EARTH_REA.radius + 12_000.0) * normalize(np.r_[up[:2], up[2]] + [0.0, 0.002, 0.0])
    v = 450.0 * (math.sin(math.radians(50)) * up + math.cos(math.radians(50)) * east) + np.cross([0, 0, EARTH_REA.rotation_rate], r)
    q = quaternion_from_euler_zyx(0.3, -0.9, -1.2)
    return r, v, 300_000.0, 3.5e6, q


def test_initial_acceleration_closed_form():
    # at lift-off V_rel = 10 m/s along body X: aero is pure axial drag, thrust along local up
    x = np.r_[START.position, START.velocity, VEHICLE.initial_mass]
    u = np.r_[VEHICLE.max_thrust, START.quaternion]
    f = truth_dynamics(0.0, x, u, VEHICLE, ATM, SimplifiedAerodynamics())
    up = START.position / np.linalg.norm(START.position)
    drag = 0.5 * ATM.density(10.0) * 100.0 * 0.6 * 61.0
    expected = (VEHICLE.max_thrust - drag) / VEHICLE.initial_mass - EARTH_REA.mu / np.linalg.norm(START.position) ** 2
    np.testing.assert_allclose(f[3:6], expected * up, rtol=1e-12, atol=1e-12)
    assert f[6] == pytest.approx(-VEHICLE.max_thrust / (STANDARD_GRAVITY * 300.0), rel=1e-14)
    assert VEHICLE.max_thrust == pytest.approx(4.5070e6, rel=1e-4)  # note §2.6 derived


@pytest.mark.parametrize("aero_numeric, aero_symbolic", [
    (SimplifiedAerodynamics(), SimplifiedAerodynamics()),
    (None, "smooth_tabular"),
])
def test_casadi_eom_equals_float_eom(aero_numeric, aero_symbolic):
    smooth_atm = SmoothAtmosphere()
    if aero_symbolic == "smooth_tabular":
        aero_symbolic = aero_numeric = SmoothTabularAerodynamics()
    r, v, m, thrust, q = climbing_state()
    x = ca.SX.sym("x", 12)
    rates = translational_dynamics(tuple(ca.vertsplit(x[0:3])), tuple(ca.vertsplit(x[3:6])), x[6], x[7],
                                   tuple(ca.vertsplit(x[8:12])), planet=EARTH_REA, atmosphere=smooth_atm,
                                   aerodynamics=aero_symbolic, exhaust_velocity=VEHICLE.exhaust_velocity)
    f = ca.Function("f", [x], [ca.vertcat(*rates.position_rate, *rates.velocity_rate, rates.mass_rate)])
    sym = np.array(f(np.r_[r, v, m, thrust, q])).ravel()
    num = translational_dynamics(tuple(r), tuple(v), m, thrust, tuple(q), planet=EARTH_REA, atmosphere=smooth_atm,
                                 aerodynamics=aero_numeric, exhaust_velocity=VEHICLE.exhaust_velocity)
    np.testing.assert_allclose(sym, np.r_[num.position_rate, num.velocity_rate, num.mass_rate], rtol=1e-12)
    # and the smooth guidance model is within the atmosphere-spline error of the exact truth model
    truth = truth_dynamics(0.0, np.r_[r, v, m], np.r_[thrust, q], VEHICLE, ATM, SimplifiedAerodynamics())
    if isinstance(aero_numeric, SimplifiedAerodynamics):
        np.testing.assert_allclose(sym, truth, rtol=1e-4)


def test_eom_vectorised_over_nodes_with_numpy():
    r, v, m, thrust, q = climbing_state()
    n = 5
    rows = lambda a: np.repeat(np.asarray(a, dtype=float)[:, None], n, axis=1)  # noqa: E731
    aero = SimplifiedAerodynamics()
    from ps_guidance.models import ExponentialAtmosphere
    exp_atm = ExponentialAtmosphere()
    vec = translational_dynamics(tuple(rows(r)), tuple(rows(v)), np.full(n, m), np.full(n, thrust), tuple(rows(q)),
                                 planet=EARTH_REA, atmosphere=exp_atm, aerodynamics=aero, exhaust_velocity=2942.0)
    one = translational_dynamics(tuple(r), tuple(v), m, thrust, tuple(q), planet=EARTH_REA, atmosphere=exp_atm,
                                 aerodynamics=aero, exhaust_velocity=2942.0)
    np.testing.assert_allclose(np.array(vec.velocity_rate)[:, 3], one.velocity_rate, rtol=1e-14)


def test_sensed_acceleration_and_q_path_functions():
    r, v, m, thrust, q = climbing_state()
    fq = flight_quantities(tuple(r), tuple(v), m, thrust, tuple(q), planet=EARTH_REA, atmosphere=ATM,
                           aerodynamics=SimplifiedAerodynamics())
    vrel = v - np.cross([0, 0, EARTH_REA.rotation_rate], r)
    assert fq.dynamic_pressure == pytest.approx(0.5 * ATM.density(12_000.0 + 0.0) * vrel @ vrel, rel=1e-3)
    total = (np.array(fq.thrust) + np.array(fq.aerodynamic_force)) / m
    assert sensed_acceleration_g(fq) == pytest.approx(np.linalg.norm(total) / STANDARD_GRAVITY, rel=1e-14)
    # aero force magnitude = q A_ref |C_B|
    cb = SimplifiedAerodynamics().body_coefficients(*fq.body_velocity)
    assert np.linalg.norm(fq.aerodynamic_force) == pytest.approx(fq.dynamic_pressure * 61.0 * np.linalg.norm(cb), rel=1e-12)


def test_dispersions():
    r, v, m, thrust, q = climbing_state()
    x, u = np.r_[r, v, m], np.r_[thrust, q]
    aero = TabularAerodynamics()
    nominal = truth_dynamics(0.0, x, u, VEHICLE, ATM, aero)
    hot = truth_dynamics(0.0, x, u, VEHICLE, ATM, aero, Dispersions(thrust_scale=1.02, isp_scale=0.99))
    assert hot[6] == pytest.approx(nominal[6] * 1.02 / 0.99, rel=1e-14)
    # density +10 %: the aerodynamic acceleration scales by 1.1, thrust and gravity do not
    fq = flight_quantities(tuple(r), tuple(v), m, thrust, tuple(q), planet=EARTH_REA, atmosphere=ATM, aerodynamics=aero)
    dense = truth_dynamics(0.0, x, u, VEHICLE, ATM, aero, Dispersions(density_scale=1.1))
    np.testing.assert_allclose(dense[3:6] - nominal[3:6], 0.1 * np.array(fq.aerodynamic_force) / m, rtol=1e-9)
    # a wind equal to the vehicle's air-relative velocity removes all aerodynamic force
    vrel = tuple(v - np.cross([0, 0, EARTH_REA.rotation_rate], r))
    calm = truth_dynamics(0.0, x, u, VEHICLE, ATM, aero, Dispersions(wind=lambda t, *pos: vrel))
    np.testing.assert_allclose(calm[3:6], nominal[3:6] - np.array(fq.aerodynamic_force) / m, rtol=1e-9)
    # nozzle back-pressure: loss p A_e along the thrust axis
    loss = truth_dynamics(0.0, x, u, VEHICLE, ATM, aero, Dispersions(nozzle_exit_area=20.0))
    assert np.linalg.norm(nominal[3:6] - loss[3:6]) == pytest.approx(ATM.pressure(12_000.0 + 0.0) * 20.0 / m, rel=1e-3)


def test_wind_profile_is_horizontal():
    wind = AltitudeWindProfile([0.0, 10e3, 20e3], [0.0, 30.0, 10.0], [0.0, -5.0, 0.0], EARTH_REA.radius)
    r = START.position * (EARTH_REA.radius + 10e3) / np.linalg.norm(START.position)
    w = np.array(wind(0.0, *r))
    assert abs(w @ r) < 1e-6 * np.linalg.norm(r)
    assert np.linalg.norm(w) == pytest.approx(math.hypot(30.0, 5.0))
    assert w[1] == pytest.approx(30.0)  # east at longitude 0 is inertial +Y


def test_wind_profile_components_are_the_truth_profile_on_every_backend():
    """``components`` (the form the open-loop yardstick's NLP flies) is the truth's ``__call__``: the same
    interpolation, held constant below the first and above the last knot, kinks included, with floats,
    numpy arrays and CasADi symbols."""
    wind = AltitudeWindProfile([0.0, 6e3, 12e3, 17e3, 25e3, 1e6], [0.0, -15.0, -30.0, -15.0, 0.0, 0.0],
                               [0.0, 4.0, 8.0, 4.0, 0.0, 0.0], EARTH_REA.radius)
    rng = np.random.default_rng(3)
    x = ca.SX.sym("r", 3)
    symbolic = ca.Function("w", [x], [ca.vertcat(*wind.components(x[0], x[1], x[2]))])
    for h in (-50.0, 0.0, 10.0, 5999.0, 6000.0, 9000.0, 12e3, 16e3, 20e3, 25e3, 40e3, 3e6):
        d = rng.normal(size=3)
        r = (EARTH_REA.radius + h) * d / np.linalg.norm(d)
        truth = np.array(wind(0.0, *r))
        np.testing.assert_allclose(wind.components(*r), truth, atol=1e-9)
        np.testing.assert_allclose(np.array(symbolic(r)).ravel(), truth, atol=1e-9)
        np.testing.assert_allclose(np.array(wind.components(*(np.array([c, c]) for c in r)))[:, 1], truth,
                                   atol=1e-9)
    assert AltitudeWindProfile.from_key(wind.key).key == wind.key and hash(wind.key)


def test_coast_in_vacuum_conserves_energy_with_rk4():
    # unpowered, aerodynamics switched off by a zero density dispersion: pure Kepler motion, energy conserved
    vacuum = Dispersions(density_scale=0.0)
    r0 = np.array([EARTH_REA.radius + 500e3, 0.0, 0.0])
    v0 = np.array([0.0, 7000.0, 2500.0])
    x = np.r_[r0, v0, 1000.0]
    u = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    aero = SimplifiedAerodynamics()
    dt = 5.0
    energy = lambda s: 0.5 * s[3:6] @ s[3:6] - EARTH_REA.mu / np.linalg.norm(s[:3])  # noqa: E731
    e0 = energy(x)
    for k in range(200):
        t = k * dt
        k1 = truth_dynamics(t, x, u, VEHICLE, ATM, aero, vacuum)
        k2 = truth_dynamics(t, x + 0.5 * dt * k1, u, VEHICLE, ATM, aero, vacuum)
        k3 = truth_dynamics(t, x + 0.5 * dt * k2, u, VEHICLE, ATM, aero, vacuum)
        k4 = truth_dynamics(t, x + dt * k3, u, VEHICLE, ATM, aero, vacuum)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert abs(energy(x) / e0 - 1) < 1e-9
    assert x[6] == 1000.0


def test_truth_dynamics_speed():
    # goal: a few tens of microseconds per call (measured ~7 us simplified, ~12 us tabular on this machine)
    r, v, m, thrust, q = climbing_state()
    x, u = np.r_[r, v, m], np.r_[thrust, q]
    for aero in (SimplifiedAerodynamics(), TabularAerodynamics()):
        n = 2000
        t0 = time.perf_counter()
        for _ in range(n):
            truth_dynamics(0.0, x, u, VEHICLE, ATM, aero)
        per_call = (time.perf_counter() - t0) / n
        assert per_call < 100e-6, per_call  # generous bound for a shared 2-core machine


def test_truth_path_does_not_import_casadi():
    code = ("import sys, numpy as np\n"
            "from ps_guidance.models import truth_dynamics, REA_TWO_STAGE, UsStandardAtmosphere1976, TabularAerodynamics\n"
            "v = REA_TWO_STAGE.vehicle\n"
            "truth_dynamics(0.0, np.array([6.4e6, 0, 0, 0, 7000.0, 0, 2e5]), np.array([1e6, 0, 0, 0, 1.0]), v,"
            " UsStandardAtmosphere1976(), TabularAerodynamics())\n"
            "assert 'casadi' not in sys.modules, 'casadi imported'\n")
    repo_root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=repo_root)


def test_two_stage_vehicle_tables_7_2_to_7_4():
    v = REA_TWO_STAGE.vehicle
    assert v.initial_mass == 382_990.0
    assert v.stage_mass_bounds(0) == pytest.approx((175_764.02, 382_990.0), abs=0.01)
    assert v.stage_mass_bounds(1) == pytest.approx((15_793.93, 134_040.0), abs=0.01)
    assert v.stages[0].propellant_mass == pytest.approx(207_225.98, abs=0.01)
    assert v.exhaust_velocity == pytest.approx(2941.995, abs=1e-3)
    assert REA_SINGLE_STAGE_GUIDANCE.vehicle.final_dry_mass == pytest.approx(3829.9)
    assert REA_TWO_STAGE.limits.max_dynamic_pressure == 15_000.0 and REA_TWO_STAGE.limits.max_sensed_acceleration_g == 4.0


@pytest.mark.parametrize("aero", [SimplifiedAerodynamics(), TabularAerodynamics()], ids=["simplified", "tabular"])
def test_eom_with_body_axes_equal_the_eom_with_their_quaternion(aero):
    """flight_quantities of a thrust direction's frame (BodyAxes, the thrust-direction guidance NLPs) against
    the same frame as a quaternion (quaternions_from_thrust_directions): every force to rounding. Plane normal:
    the launch plane's (body +Z east at lift-off)."""
    from ps_guidance.models import quaternions_from_thrust_directions, thrust_direction_axes
    from ps_guidance.problems.rea.ascent_model import orbit_plane_axes
    normal = orbit_plane_axes(REA_SINGLE_STAGE_GUIDANCE)[2]
    r, v, m, thrust, q = climbing_state()
    u = np.asarray(v) / np.linalg.norm(v) + [0.02, -0.03, 0.01]        # a few degrees off the velocity
    u /= np.linalg.norm(u)
    q_u = quaternions_from_thrust_directions(u, normal)[0]
    kwargs = dict(planet=EARTH_REA, atmosphere=ATM, aerodynamics=aero)
    by_quaternion = flight_quantities(tuple(r), tuple(v), m, thrust, tuple(q_u), **kwargs)
    by_axes = flight_quantities(tuple(r), tuple(v), m, thrust, thrust_direction_axes(*u, normal), **kwargs)
    for name in ("body_velocity", "thrust", "aerodynamic_force", "sensed_acceleration"):
        np.testing.assert_allclose(getattr(by_axes, name), getattr(by_quaternion, name), rtol=1e-12, atol=1e-9)
