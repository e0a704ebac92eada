"""Independent reference: the paper's reduced closed loop, eq. (18), (20), (22), (25), (32),
(33), solved with scipy at tight tolerance. Shares no code with the FMU: omega_d' is the
directional derivative of eq. (22) along eq. (18), taken by complex-step differentiation
instead of the FMU's hand-derived formula.

State: e_y, e_theta, e_omega = omega - omega_d, rho_hat. The speed v is held at v_ref (the
paper assumes the speed loop), and eq. (25) with the wheel radius restored gives
omega' = a u2 with a = b / (2 r J).
"""
import numpy as np
from scipy.integrate import solve_ivp

PAPER = dict(R=2.0, v=1.0, b=0.5, r=0.1, J=0.5, k1=2.0, k2=2.0, gamma=2.0,
             e_y0=0.5, e_theta0=0.2, e_omega0=0.1, a_hat0=1.0)


def omega_r(e_y, e_theta, p):
    c_r = 1.0 / p["R"]
    return c_r * p["v"] * np.cos(e_theta) / (1.0 - c_r * e_y)  # eq. (20)


def omega_d(e_y, e_theta, p):
    return -e_y * p["v"] + omega_r(e_y, e_theta, p) - p["k1"] * e_theta  # eq. (22)


def rhs(_t, s, p):
    e_y, e_theta, e_omega, rho_hat = s
    a = p["b"] / (2.0 * p["r"] * p["J"])
    w_d = omega_d(e_y, e_theta, p)
    omega = w_d + e_omega
    e_y_dot = p["v"] * np.sin(e_theta)  # eq. (18)
    e_theta_dot = omega - omega_r(e_y, e_theta, p)
    h = 1e-30  # complex step: exact directional derivative of eq. (22)
    w_d_dot = np.imag(omega_d(e_y + 1j * h * e_y_dot, e_theta + 1j * h * e_theta_dot, p)) / h
    w = -p["k2"] * e_omega + w_d_dot
    u2 = rho_hat * w  # eq. (32)
    rho_hat_dot = -p["gamma"] * e_omega * w  # eq. (33)
    return [e_y_dot, e_theta_dot, a * u2 - w_d_dot, rho_hat_dot]


def solve(t_eval, **overrides):
    p = dict(PAPER, **overrides)
    s0 = [p["e_y0"], p["e_theta0"], p["e_omega0"], 1.0 / p["a_hat0"]]
    sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]), s0, method="DOP853", t_eval=t_eval,
                    rtol=1e-13, atol=1e-13, args=(p,))
    assert sol.success, sol.message
    e_y, e_theta, e_omega, rho_hat = sol.y
    return dict(e_y=e_y, e_theta=e_theta, e_omega=e_omega, rho_hat=rho_hat)
