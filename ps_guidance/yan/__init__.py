"""Offline closed-loop studies of Yan (2006) Ch. II–III, without ROS (docs/yan.md):

* :mod:`.pendulum_flight` — inverted pendulum: outer receding-horizon LGL re-solves, inner LTV tracking QP,
  process/measurement noise with an EKF, computation delays with and without compensation, costate check;
* :mod:`.slew_study` — NPSAT1 time-optimal magnetic slews: optimum, switching functions, start-time sweep,
  cold vs warm starts, local minima;
* :mod:`.stabilization` — the pseudospectral LQ control law vs the Riccati solution, and the receding-horizon
  magnetic stabilisation in an eccentric orbit.
"""
