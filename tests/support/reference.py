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


def solve_tight(t_eval, **overrides):
    """The same solution integrated from each point of `t_eval` to the next (steps end on
    them, no dense output): converges to about 1e-13, where `solve`'s interpolant between
    steps is good to about 1e-9 in e_omega."""
    p = dict(PAPER, **overrides)
    s = np.array([p["e_y0"], p["e_theta0"], p["e_omega0"], 1.0 / p["a_hat0"]])
    out = [s]
    for a, b in zip(t_eval[:-1], t_eval[1:]):
        sol = solve_ivp(rhs, (a, b), s, method="DOP853", rtol=1e-13, atol=1e-13, args=(p,))
        assert sol.success, sol.message
        s = sol.y[:, -1]
        out.append(s)
    e_y, e_theta, e_omega, rho_hat = np.array(out).T
    return dict(e_y=e_y, e_theta=e_theta, e_omega=e_omega, rho_hat=rho_hat)


# ---- references for the cross-check layout (python tests/support/reference.py MODEL OUT.csv) ----

def paper_start(p=PAPER):
    """The pose and velocities of the Section 5 start: P on the normal of the circle at
    s = 0 (the point (R, 0), heading pi/2), e_y inside, e_theta off the tangent, and
    omega = omega_d(0) + e_omega(0) with eq. (22)."""
    return dict(x=p["R"] - p["e_y0"], y=0.0, theta=np.pi / 2 + p["e_theta0"], v=p["v"],
                omega=omega_d(p["e_y0"], p["e_theta0"], p) + p["e_omega0"])


START = paper_start()
PLANT = dict(m=9.0, J=0.5, b=0.5, r=0.1, c=0.0, x0=START["x"], y0=START["y"],
             theta0=START["theta"], v0=START["v"], omega0=START["omega"], tau1=0.05, tau2=0.02)
CONTROLLER_INPUTS = dict(START, v_ref=1.0)


def plant_solution(t_eval, **overrides):
    """The plant in body-frame form, m v' - m c omega^2 = u1/r and
    J omega' + m c v omega = b u2/(2 r), under constant torques: independent of the FMU's
    wheel-space form M phi'' + H phi' = tau."""
    p = dict(PLANT, **overrides)
    u1, u2 = p["tau1"] + p["tau2"], p["tau1"] - p["tau2"]

    def rhs(_t, s):
        x, y, theta, v, omega = s
        return [v * np.cos(theta), v * np.sin(theta), omega,
                p["c"] * omega ** 2 + u1 / (p["m"] * p["r"]),
                (p["b"] * u2 / (2 * p["r"]) - p["m"] * p["c"] * v * omega) / p["J"]]

    s0 = [p["x0"], p["y0"], p["theta0"], p["v0"], p["omega0"]]
    sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]), s0, method="DOP853", t_eval=t_eval,
                    rtol=1e-13, atol=1e-13)
    assert sol.success, sol.message
    x, y, theta, v, omega = sol.y
    return dict(x=x, y=y, theta=theta, v=v, omega=omega,
                phi1_dot=(v + p["b"] * omega / 2) / p["r"],
                phi2_dot=(v - p["b"] * omega / 2) / p["r"])


def controller_solution(t_eval, k1=2.0, k2=2.0, gamma=2.0, R=2.0, a_hat0=1.0):
    """The digital controller with its inputs held: the projection (17), eq. (20), (22) and
    omega_d' along (18) are constant, so rho_hat of (33) is linear in time, and (32) and the
    inverse of (26) give the torques (u1 = 0 at v = v_ref)."""
    m = CONTROLLER_INPUTS
    rho = np.hypot(m["x"], m["y"])
    psi = np.arctan2(m["y"], m["x"])
    e_y = R - rho
    e_theta = (m["theta"] - psi - np.pi / 2 + np.pi) % (2 * np.pi) - np.pi
    p = dict(PAPER, R=R, v=m["v"], k1=k1)
    w_d = omega_d(e_y, e_theta, p)
    e_y_dot = m["v"] * np.sin(e_theta)
    e_theta_dot = m["omega"] - omega_r(e_y, e_theta, p)
    h = 1e-30
    w_d_dot = np.imag(omega_d(e_y + 1j * h * e_y_dot, e_theta + 1j * h * e_theta_dot, p)) / h
    e_omega = m["omega"] - w_d
    w = -k2 * e_omega + w_d_dot
    t = np.asarray(t_eval)
    rho_hat = 1.0 / a_hat0 - gamma * e_omega * w * t
    u2 = rho_hat * w
    ones = np.ones_like(t)
    return dict(tau1=u2 / 2, tau2=-u2 / 2, e_y=e_y * ones, e_theta=e_theta * ones,
                e_omega=e_omega * ones, omega_d=w_d * ones, rho_hat=rho_hat)


REFERENCES = {
    "DiffDriveRobot": lambda t: solve(t),
    "DiffDrivePlant": lambda t: plant_solution(t),
    "AdaptivePathController": lambda t: controller_solution(t),
}
INPUTS = {
    "DiffDrivePlant": {"tau1": PLANT["tau1"], "tau2": PLANT["tau2"]},
    "AdaptivePathController": CONTROLLER_INPUTS,
}


def write_csv(path, time, columns):
    names = ["time", *columns]
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for i, t in enumerate(time):
            f.write(",".join(repr(float(v)) for v in [t, *(columns[n][i] for n in columns)]))
            f.write("\n")


if __name__ == "__main__":
    import sys

    model, out = sys.argv[1], sys.argv[2]
    time = np.linspace(0.0, 20.0, 2001)
    write_csv(out, time, REFERENCES[model](time))
    if model in INPUTS and len(sys.argv) > 3:
        write_csv(sys.argv[3], np.array([0.0, 20.0]),
                  {k: np.array([v, v]) for k, v in INPUTS[model].items()})


# ---- the coupling extension (the book's "Beyond the paper"), on the body-frame plant ----

COUPLED = dict(PAPER, m=9.0, c=0.1, m_nom=None, k_v=5.0, v_ref=1.0, adapt=True,
               gamma_beta=10.0, gamma_mu=200.0, beta_hat0=0.0, mu_hat0=0.0)


def coupled_rhs(_t, s, p):
    """The robot with its centre of mass c ahead of the axle, m v' - m c omega^2 = u1 / r,
    J omega' + m c v omega = b u2 / (2 r), on the circle's error kinematics (18), (20),
    under eq. (22) and the extended inner loops (or the paper's with adapt False).
    omega_d' and g = d omega_d / d v by complex steps of eq. (22)."""
    e_y, e_theta, v, omega, rho_hat, beta_hat, mu_hat = s
    m_nom = p["m"] if p["m_nom"] is None else p["m_nom"]

    def w_d(e_y, e_theta, v):  # eq. (22) at the speed v
        return omega_d(e_y, e_theta, dict(p, v=v))

    e_v = v - p["v_ref"]
    nu_v = -p["k_v"] * e_v
    e_y_dot = v * np.sin(e_theta)
    e_theta_dot = omega - omega_r(e_y, e_theta, dict(p, v=v))
    h = 1e-30
    w_d_dot = np.imag(w_d(e_y + 1j * h * e_y_dot, e_theta + 1j * h * e_theta_dot,
                          v + 1j * h * nu_v)) / h
    g = np.imag(w_d(e_y, e_theta, v + 1j * h)) / h
    e_omega = omega - w_d(e_y, e_theta, v)
    nu = w_d_dot - p["k2"] * e_omega
    if p["adapt"]:
        u2 = rho_hat * nu + beta_hat * v * omega
        u1 = p["r"] * (m_nom * nu_v - mu_hat * omega ** 2)
        beta_dot = -p["gamma_beta"] * e_omega * v * omega
        mu_dot = p["gamma_mu"] * omega ** 2 * (e_v - g * e_omega)
    else:
        u2 = rho_hat * nu
        u1 = p["r"] * m_nom * nu_v
        beta_dot = mu_dot = 0.0
    v_dot = u1 / (p["m"] * p["r"]) + p["c"] * omega ** 2
    omega_dot = (p["b"] * u2 / (2 * p["r"]) - p["m"] * p["c"] * v * omega) / p["J"]
    rho_dot = -p["gamma"] * e_omega * nu
    return [e_y_dot, e_theta_dot, v_dot, omega_dot, rho_dot, beta_dot, mu_dot]


def coupled_solution(t_eval, **overrides):
    """coupled_rhs integrated from each point of `t_eval` to the next (DOP853, 1e-13)."""
    p = dict(COUPLED, **overrides)
    v0 = p["v_ref"]
    w_d0 = omega_d(p["e_y0"], p["e_theta0"], dict(p, v=v0))
    s = np.array([p["e_y0"], p["e_theta0"], v0, w_d0 + p["e_omega0"], 1.0 / p["a_hat0"],
                  p["beta_hat0"], p["mu_hat0"]])
    out = [s]
    for a, b in zip(t_eval[:-1], t_eval[1:]):
        sol = solve_ivp(coupled_rhs, (a, b), s, method="DOP853", rtol=1e-13, atol=1e-13,
                        args=(p,))
        assert sol.success, sol.message
        s = sol.y[:, -1]
        out.append(s)
    names = ["e_y", "e_theta", "v", "omega", "rho_hat", "beta_hat", "mu_hat"]
    table = np.array(out).T
    return dict(zip(names, table))
