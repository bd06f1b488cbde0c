"""Online estimation, inside guidance, of what it cannot know before flight: the delivered thrust, and the
density of the air flown through (from air data, :class:`AirDensityEstimator` below).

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
    min_q_pa : readings below this q are not used (their relative error grows as q falls).
    bounds, wind_bounds : plausibility ranges (a bad reading must not move the planner's air far).
    """

    forgetting: float = 0.95
    wind_forgetting: float = 0.5
    min_q_pa: float = 1000.0
    bounds: tuple[float, float] = (0.7, 1.3)
    wind_bounds: tuple[float, float] = (0.6, 1.6)
    scale: float = 1.0
    q_factor: float = 1.0
    samples: int = 0

    def __post_init__(self):
        self._density, self._wind = ForgettingMean(self.forgetting), ForgettingMean(self.wind_forgetting)

    def update(self, dynamic_pressure: float, airspeed: float, model_density: float,
               model_airspeed: float | None = None) -> float:
        """One reading against ``model_density`` (the planner's air at the measured altitude, before this
        estimate) and ``model_airspeed`` (the planner's wind-free |V − Ω×R|; None: no wind factor); returns the
        new density scale (unchanged when the reading is unusable; the wind factor then returns to 1)."""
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
            self.q_factor = float(np.clip(self._wind.add((airspeed / model_airspeed) ** 2), *self.wind_bounds))
        return self.scale


__all__ = ["AirDensityEstimator", "ForgettingMean", "ThrustScaleEstimator"]
