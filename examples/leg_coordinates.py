"""Leg coordinates of the paper's posture: leg length, leg-frame velocity, statics, PD torques.

Run: python examples/leg_coordinates.py
"""

import math

import numpy as np

from afo_opt import LegParameters
from afo_opt import leg_coords as lc
from afo_opt.gains import pd_gains_from_pole
from afo_opt.model import LegModel

params = LegParameters()
leg = LegModel.from_params(params)
l = params.l_m

theta1, theta2 = 1.8, 0.4  # treading in: the hip behind the ankle
d = -1.0 / (2 * l * math.cos(0.2))  # both links turning clockwise: hip forward at 1 m/s
dtheta1, dtheta12 = d, d

lm = lc.leg_length_m(theta2, l)
v_lx, v_ly = lc.leg_velocity_mps(theta2, dtheta1, dtheta12, l)
print(f"leg length lm = {lm:.4f} m, leg angle alpha = {lc.leg_angle_rad(theta1, theta2):.3f} rad")
print(f"leg-frame velocity v_lx = {v_lx:+.4f} m/s, v_ly = {v_ly:+.4f} m/s (forward, erratum E1)")

# The paper's PD law (eq 9-10) in the leg frame, mapped by statics (eq 5) to the actuators.
gains = pd_gains_from_pole(50.0, params.m0_kg)
f_lx = gains.Kp_Npm * (params.lm_ref_m - lm) + gains.Kdx_Nspm * (0.0 - v_lx)
f_ly = gains.Kdy_Nspm * (1.2 - v_ly)
tau1, tau12 = lc.torques_from_leg_force(theta2, f_lx, f_ly, l)
print(f"PD force f_l = ({f_lx:+.1f}, {f_ly:+.1f}) N -> tau1 = {tau1:+.2f} N m, tau12 = {tau12:+.2f} N m")

# The same force through Pinocchio: the hip acceleration it produces, and the ground's reaction.
q, v = np.array([theta1, theta2]), np.array([dtheta1, dtheta12 - dtheta1])
a = leg.forward_dynamics(q, v, np.array([tau1, tau12]))
grf = leg.ground_reaction_N(q, v, a)
print(f"joint accelerations = {a.round(2)} rad/s^2, ground reaction = {grf.round(1)} N")
assert abs(v_ly - 1.0) < 1e-12
