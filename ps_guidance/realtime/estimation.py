"""Online estimation, inside guidance, of what it cannot know before flight: the delivered thrust, the
density of the air flown through (from air data, :class:`AirDensityEstimator` below), and the error of its
own axial force coefficient as a function of Mach (:class:`AxialForceEstimator` below).

The guidance model flies nominal thrust; the vehicle delivers ``s · T_cmd`` with s unknown (±2 % in the
dispersed flights). Between two measured states the velocity the model predicts under the commands
flown differs from the measured one by about (s − ŝ) · Δv_T, where Δv_T = ∫ T_cmd X_body / m dt is the
thrust's share of the model's velocity change and ŝ the scale the model already uses. Every such pair is
one scalar least-squares sample ŝ + (Δv_Tᵀ r) / |Δv_T|²; they are averaged with weights |Δv_T|² (the
velocity noise is the same for every sample) and exponential forgetting.

Only what a flight computer has is used: the navigation states (position, velocity, mass) and the
commands guidance itself issued. The aerodynamic force is the other unknown along the same axis (body +X
is close to the wind axis), and Case IV's model aerodynamics are wrong by up to 2× (tabular truth
against simplified guidance), so samples are taken only where the model's dynamic pressure stays below
``q_gate_pa`` along the whole interval (5 Pa: at 50 Pa the Case IV drag mismatch still biased the
estimate by +0.1 %): above ~80 km, i.e. the upper-stage burns whose cutoff the
estimate serves.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class ForgettingMean:
    """A weighted mean with exponential forgetting: each sample enters with its weight, and the weight of
    everything before it is multiplied by ``forgetting`` (0.9: about the last 10 samples count)."""

    forgetting: float
    weight: float = 0.0
    weighted_sum: float = 0.0

    def add(self, value: float, weight: float = 1.0) -> float:
        self.weight = self.forgetting * self.weight + weight
        self.weighted_sum = self.forgetting * self.weighted_sum + weight * value
        return self.weighted_sum / self.weight

    def reset(self) -> None:
        self.weight = self.weighted_sum = 0.0


@dataclass
class ForgettingLine:
    """A straight line fitted by least squares with exponential forgetting (sample i of k weighs
    ``forgetting`` ** (k − i)); :meth:`add` returns the line's value at the new sample's time.

    Why a line and not a mean: a mean lags a ramp by forgetting / (1 − forgetting) samples (0.8: 4). The wind's
    effect on q ramps while the vehicle climbs into a jet, and a lagging estimate lets the truth's q run over the
    plan's limit. The line has no lag on a ramp, and at 0.9 its noise is that of the 0.8 mean (the steps between
    readings: 0.0020 against 0.0021 per 1 % reading noise; tests/realtime/test_air_estimation.py)."""

    forgetting: float
    _sums: tuple = (0.0, 0.0, 0.0, 0.0, 0.0)     # Σw, Σw τ, Σw τ², Σw y, Σw τ y; τ = t − first sample's t
    _origin: float | None = None

    def add(self, time: float, value: float) -> float:
        if self._origin is None:
            self._origin = float(time)
        tau, f = float(time) - self._origin, self.forgetting
        s0, s1, s2, y0, y1 = (f * x for x in self._sums)
        s0, s1, s2, y0, y1 = s0 + 1.0, s1 + tau, s2 + tau * tau, y0 + value, y1 + tau * value
        self._sums = (s0, s1, s2, y0, y1)
        determinant = s0 * s2 - s1 * s1
        if determinant <= 1e-9 * s0 * max(s2, 1.0):      # one sample (or all at one time): the mean
            return y0 / s0
        slope = (s0 * y1 - s1 * y0) / determinant
        return (y0 - slope * s1) / s0 + slope * tau

    def reset(self) -> None:
        self._sums, self._origin = (0.0, 0.0, 0.0, 0.0, 0.0), None


@dataclass
class ThrustScaleEstimator:
    """Delivered / model thrust, from pairs of measured states (see the module docstring).

    forgetting : weight kept by the past per sample (0.9: about the last 10 samples count).
    q_gate_pa : samples only where the model's q stays below this along the interval.
    min_thrust_dv : minimum |Δv_T| [m/s] of a sample (burning long enough for the scale to show).
    max_interval_s : pairs further apart are not used (prediction error grows with the interval).
    step_s : RK4 step of the prediction between the pair (exo-atmospheric, smooth: 0.25 s is accurate to
        well below the navigation noise and costs a fifth of the 0.05 s delay-prediction step).
    bounds : the estimate is clipped to this range (a plausibility guard against a bad sample).
    """

    forgetting: float = 0.9
    q_gate_pa: float = 5.0
    min_thrust_dv: float = 2.0
    max_interval_s: float = 5.0
    bounds: tuple[float, float] = (0.8, 1.2)
    step_s: float = 0.25
    scale: float = 1.0
    samples: int = 0

    def __post_init__(self):
        self._mean = ForgettingMean(self.forgetting)

    def update(self, residual: np.ndarray, thrust_dv: np.ndarray, model_scale: float) -> float:
        """One sample: ``residual`` = measured − predicted velocity at the end of the interval, with the
        model flying ``model_scale`` · T_cmd; ``thrust_dv`` = ∫ T_cmd X_body / m dt along the prediction."""
        power = float(thrust_dv @ thrust_dv)
        if power < self.min_thrust_dv ** 2 or not np.all(np.isfinite(residual)):
            return self.scale
        sample = model_scale + float(thrust_dv @ residual) / power
        self.samples += 1
        self.scale = float(np.clip(self._mean.add(sample, power), *self.bounds))
        return self.scale


@dataclass
class AirDensityEstimator:
    """The air flown through, from air-data readings of dynamic pressure q and true airspeed V_air: its density
    against the planned one, and the wind's present effect on q.

    * **Density.** Each reading gives the density the vehicle is in, rho = 2 q / V_air², and the sample is its
      ratio to the planner's air at the measured altitude. That is free of the wind (V_air is wind-relative)
      and of the aerodynamic model (no force is involved; Case IV's 2x drag mismatch cannot leak in, as it
      would into an accelerometer drag residual). Averaged with exponential forgetting ``forgetting`` (the
      truth's density error need not be one constant at every altitude), clipped to ``bounds``.
    * **Wind factor** (q_factor). The planner has no wind, so its q is ½ rho |V − Ω×R|²; the air data say the
      airspeed is V_air. (V_air / |V − Ω×R|)² is what the wind does to q now; it changes within seconds
      through a jet, so it is averaged with the faster ``wind_forgetting`` and only trusted for the near term
      (the guidance NLP applies it to the q limit of its near phase). No usable reading: 1.

    forgetting : weight kept by the past per density sample (0.95 at one reading per second: ~20 s).
    wind_forgetting : the same for the wind factor (0.5: the last 2–3 readings).
    wind_trend : the wind factor is a line fitted over the readings' times (:class:`ForgettingLine`, no lag on a
        ramp) instead of a mean.
    min_q_pa : readings below this q are not used (their relative error grows as q falls).
    bounds, wind_bounds : plausibility ranges (a bad reading must not move the planner's air far).
    """

    forgetting: float = 0.95
    wind_forgetting: float = 0.5
    wind_trend: bool = False
    min_q_pa: float = 1000.0
    bounds: tuple[float, float] = (0.7, 1.3)
    wind_bounds: tuple[float, float] = (0.6, 1.6)
    scale: float = 1.0
    q_factor: float = 1.0
    samples: int = 0

    def __post_init__(self):
        for name in ("forgetting", "wind_forgetting"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:        # NaN fails too
                raise ValueError(f"AirDensityEstimator.{name} must be within [0, 1] (the weight the past keeps per "
                                 f"reading), not {value!r}")
        self._density = ForgettingMean(self.forgetting)
        self._wind = ForgettingLine(self.wind_forgetting) if self.wind_trend else ForgettingMean(self.wind_forgetting)
        self._readings = 0                               # the line's time when the caller gives none

    def update(self, dynamic_pressure: float, airspeed: float, model_density: float,
               model_airspeed: float | None = None, time: float | None = None) -> float:
        """One reading against ``model_density`` (the planner's air at the measured altitude, before this
        estimate) and ``model_airspeed`` (the planner's wind-free |V − Ω×R|; None: no wind factor), taken at
        mission ``time`` (the wind line's abscissa; None: the reading's count); returns the new density scale
        (unchanged when the reading is unusable; the wind factor then returns to 1)."""
        self._readings += 1
        usable = (math.isfinite(dynamic_pressure) and math.isfinite(airspeed) and math.isfinite(model_density)
                  and dynamic_pressure >= self.min_q_pa and airspeed > 0.0 and model_density > 0.0)
        sample = 2.0 * dynamic_pressure / (airspeed * airspeed * model_density) if usable else math.nan
        if not (usable and self.bounds[0] * 0.5 < sample < self.bounds[1] * 2.0):   # else an outlier, not air
            self.q_factor = 1.0
            self._wind.reset()
            return self.scale
        self.samples += 1
        self.scale = float(np.clip(self._density.add(sample), *self.bounds))
        if model_airspeed is not None and math.isfinite(model_airspeed) and model_airspeed > 0.0:
            sample = (airspeed / model_airspeed) ** 2
            value = (self._wind.add(self._readings if time is None else time, sample) if self.wind_trend
                     else self._wind.add(sample))
            self.q_factor = float(np.clip(value, *self.wind_bounds))
        return self.scale


class AxialForceEstimator:
    """What the guidance's axial force coefficient misses, δC_A(M) = Σ c_k φ_k(M) on a Mach basis, estimated
    jointly with the thrust scale s from the velocity residuals of pairs of measured states in the air.

    Between two measured states the engine predicts the velocity under the commands it flew (its guidance model:
    thrust scale s_used, the current correction c_used, the air-data density; no wind). Along the prediction it
    integrates Δv_T = ∫ T_cmd X_body / m dt (the thrust's share), G_k = −∫ q A φ_k(M) X_body / m dt (what a unit
    c_k adds), and W = −∫ q A C_A,used(M) X_body / m dt (the model's axial force). The truth's axial force is
    κ q A C_A,true with κ the wind's effect on q from the air data (:attr:`AirDensityEstimator.q_factor`), so the
    residual r = v_measured − v_predicted is, to first order,

        r = (s − s_used) Δv_T + κ G (c − c_used) + (κ − 1) W,

    a linear measurement z = r − (κ − 1) W + s_used Δv_T + κ G c_used = [Δv_T, κ G] θ of θ = (s, c).

    Why joint: a 1 % thrust error looks like an 8 % C_A error at 15 kPa (docs/realtime.md); the two separate
    only through their time profiles (T/m against q/m), which a joint fit over the whole ascent sees: the first
    seconds, at low q, fix s, and the growing q then fixes C_A at each Mach as it is flown.

    The prior (a Gaussian: the estimate is the posterior mean, solved in information form at every sample):
    s ~ N(1, ``thrust_sigma``²); c_k ~ N(0, ``anchor_sigma``²) with first differences c_{k+1} − c_k ~ N(0,
    ``step_sigma``²), a random walk along the knots: an unflown Mach range takes the value of the nearest flown
    one (persistence), fading slowly to the guidance's own model far from it. Noise per velocity component:
    ``velocity_sigma`` (navigation) at both ends, ``mass_sigma`` of the predicted increment (navigation mass),
    ``model_sigma`` (what no parameter explains: normal force, angle of attack) — all 1σ. ``prior_corrections``
    moves the prior's mean from the guidance's own model (0) to a previous estimate, e.g. the last flight's of
    the same vehicle (:meth:`to_json`); the spreads stay.

    Samples are taken wherever the engine burns at both ends of an interval of at most ``max_interval_s``, at
    any q. Why at any q: the samples in thin air (the first seconds, and everything above ~70 km) are where the
    thrust scale shows nearly free of the axial force, and without them the fit takes s from how well the Mach
    basis follows the table's transonic kinks. Flights that skipped them (session 13) learnt s 0.06–0.17 %
    low, which made the hypersonic C_A 11–24 % low where q is a few hundred Pa (M 8 and beyond: 0.213–0.250
    against the table's 0.28), and that is the coefficient the climb out after the apogee cut-off is predicted
    with (docs/realtime.md, session 14). A sample's Mach counts as flown (moves :attr:`frontier_mach`) only
    where the model's q is at least ``flown_min_q_pa`` at one end (below it the aerodynamic share is lost in
    the noise). The coefficients are clipped to ``bounds`` (a plausibility guard: C_A stays positive).

    What the guidance flies is :attr:`planning_corrections`, not the posterior mean itself: beyond the flown
    Mach range (knots more than one spacing above the highest nominal Mach flown, :attr:`frontier_mach`) the
    correction is the prior's mean shifted by the estimate's deviation from it *at* that Mach. Why: the knots
    just ahead of the frontier share basis weight with the Mach numbers being flown, so the posterior there
    extrapolates the local slope, and the random walk carries that to every unflown knot. In the transonic
    rise of Case IV that put C_A(M 2) at 0.94 (truth 0.50) at M 1.1, and −0.27 off the other way 10 s later,
    just when the remaining boost is being shaped (docs/realtime.md, session 10: the nominal Case IV flight
    went from −0.52 % to −0.44 % of the optimum's mass). The value at the frontier itself is what the data fix.
    """

    def __init__(self, basis, *, thrust_sigma: float = 0.02, anchor_sigma: float = 0.5, step_sigma: float = 0.08,
                 velocity_sigma: float = 0.02, mass_sigma: float = 1e-3, model_sigma: float = 0.01,
                 flown_min_q_pa: float = 500.0, max_interval_s: float = 5.0, step_s: float = 0.25,
                 bounds: tuple[float, float] = (-0.45, 0.6), prior_corrections=None):
        self.basis = basis
        self.velocity_sigma, self.mass_sigma, self.model_sigma = velocity_sigma, mass_sigma, model_sigma
        self.flown_min_q_pa, self.max_interval_s = flown_min_q_pa, max_interval_s
        self.step_s, self.bounds = step_s, bounds
        size = basis.size
        difference = np.diff(np.eye(size), axis=0)            # (K − 1) × K first differences
        prior = np.zeros((size + 1, size + 1))
        prior[0, 0] = thrust_sigma ** -2
        prior[1:, 1:] = np.eye(size) / anchor_sigma ** 2 + difference.T @ difference / step_sigma ** 2
        mean = np.zeros(size) if prior_corrections is None else np.asarray(prior_corrections, dtype=float)
        if mean.shape != (size,) or not np.all(np.isfinite(mean)):
            raise ValueError(f"prior_corrections must be {size} finite numbers (one per knot of the Mach basis)")
        self._information = prior
        self._weighted = prior @ np.concatenate([[1.0], mean])
        self.thrust_scale = 1.0
        self.prior_corrections = mean
        self.corrections = np.clip(mean, *bounds)
        self.planning_corrections = self.corrections.copy()
        self.frontier_mach: float | None = None           # the highest nominal Mach flown (None: none yet)
        self.samples = 0

    def update(self, residual: np.ndarray, thrust_dv: np.ndarray, axial_dv: np.ndarray, model_axial_dv: np.ndarray,
               q_factor: float, thrust_used: float, corrections_used: np.ndarray, mach: float,
               flown: bool = True) -> np.ndarray:
        """One interval (see the class docstring): ``residual`` r (3,), ``thrust_dv`` Δv_T (3,), ``axial_dv`` G
        (3, K), ``model_axial_dv`` W (3,), ``q_factor`` κ, the model's ``thrust_used`` and ``corrections_used``
        (what the guidance flew: :attr:`planning_corrections`), the interval's highest nominal ``mach``, and
        whether that Mach counts as flown (``flown``: q at least ``flown_min_q_pa``; it then moves
        :attr:`frontier_mach`). Returns the planning corrections (unchanged when the sample is not finite)."""
        kappa = float(q_factor) if math.isfinite(q_factor) and q_factor > 0.0 else 1.0
        regressors = np.column_stack([thrust_dv, kappa * axial_dv])
        if not (np.all(np.isfinite(residual)) and np.all(np.isfinite(regressors)) and np.all(np.isfinite(model_axial_dv))
                and math.isfinite(mach)):
            return self.planning_corrections
        z = (residual - (kappa - 1.0) * model_axial_dv + thrust_used * thrust_dv
             + kappa * axial_dv @ np.asarray(corrections_used, dtype=float))
        increment = float(np.linalg.norm(thrust_dv + model_axial_dv))
        variance = 2.0 * self.velocity_sigma ** 2 + (self.mass_sigma * increment) ** 2 + self.model_sigma ** 2
        self._information += regressors.T @ regressors / variance
        self._weighted += regressors.T @ z / variance
        theta = np.linalg.solve(self._information, self._weighted)
        self.samples += 1
        self.thrust_scale = float(theta[0])
        self.corrections = np.clip(theta[1:], *self.bounds)
        if flown:
            self.frontier_mach = max(float(mach), self.frontier_mach or 0.0)
        if self.frontier_mach is not None:
            self.planning_corrections = self._held_beyond_frontier()
        else:                                       # thin air only so far: no Mach flown, the prior everywhere
            self.planning_corrections = np.clip(self.prior_corrections, *self.bounds)
        return self.planning_corrections

    def _held_beyond_frontier(self) -> np.ndarray:
        """The posterior mean up to one knot spacing above :attr:`frontier_mach`; beyond, the prior's mean
        shifted by the posterior's deviation from it at the frontier (the class docstring says why)."""
        basis, frontier = self.basis, self.frontier_mach
        knots = basis.knots_xi
        beyond = knots > math.log(frontier + basis.offset) + (knots[1] - knots[0])
        deviation = (float(basis.evaluate(self.corrections.tolist(), frontier))
                     - float(basis.evaluate(self.prior_corrections.tolist(), frontier)))
        held = self.corrections.copy()
        held[beyond] = np.clip(self.prior_corrections[beyond] + deviation, *self.bounds)
        return held

    def axial_correction(self, mach: float) -> float:
        """δC_A at nominal Mach ``mach`` of the current estimate."""
        return float(self.basis.evaluate(self.corrections.tolist(), float(mach)))

    def to_json(self) -> dict:
        """The estimate as data (``fly --json``; ``fly --axial-prior`` reads ``corrections`` back)."""
        return {"samples": self.samples, "thrust_scale": self.thrust_scale, "frontier_nominal_mach": self.frontier_mach,
                "knots_nominal_mach": [round(float(m), 6) for m in self.basis.knots_mach],
                "corrections": [float(c) for c in self.corrections],
                "prior_corrections": [float(c) for c in self.prior_corrections]}


__all__ = ["AirDensityEstimator", "AxialForceEstimator", "ForgettingMean", "ThrustScaleEstimator"]
