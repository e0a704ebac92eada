"""examples/linearize.py against an independent linearization: the paper's reduced error
model (e_y, e_theta, e_omega, rho_hat and the speed v, eq. 17-20, 22, 32-33 with the plant's
omega' = a u2 and v' = k_v (v_ref - v) for c = 0), written here in sympy, differentiated
symbolically and evaluated at the FMU's operating point. Its eigenvalues agree where they are
distinct (k1 = 3), its characteristic polynomial's coefficients at the paper's gains (k1 = 2,
v = 1: the outer loop's s^2 + k1 s + v^2 has the double root -1, whose eigenvalues are
ill-conditioned). And the plant about a straight run: the yaw pole -m c v / J and the inputs'
gains of eq. (5), (13)."""
import numpy as np
import pytest
import sympy as sp

import linearize

# the paper's robot and gains (Section 5) and the speed loop
M, J, B, R_WHEEL, K2, GAMMA, K_V, RADIUS, V_REF = 9.0, 0.5, 0.5, 0.1, 2.0, 2.0, 5.0, 2.0, 1.0
AGREE = 1e-8


def reduced_model(k1):
    """The error dynamics' Jacobian, a function of (e_y, e_theta, e_omega, rho_hat, v)."""
    e_y, e_th, e_om, rho, v = sp.symbols("e_y e_theta e_omega rho_hat v")
    c_r, a = 1 / sp.Float(RADIUS), sp.Float(B) / (2 * R_WHEEL * J)
    s_dot = v * sp.cos(e_th) / (1 - c_r * e_y)          # eq. (20)
    omega_d = -e_y * v + c_r * s_dot - k1 * e_th          # eq. (22)
    omega = e_om + omega_d
    rates = {e_y: v * sp.sin(e_th),                        # eq. (18)
             e_th: omega - c_r * s_dot,
             v: K_V * (V_REF - v)}                         # the speed loop, c = 0
    omega_d_dot = sum(sp.diff(omega_d, q) * rate for q, rate in rates.items())
    w = -K2 * e_om + omega_d_dot                           # eq. (32)
    f = [rates[e_y], rates[e_th],
         a * rho * w - omega_d_dot,                        # e_omega' = omega' - omega_d'
         -GAMMA * e_om * w,                                # eq. (33)
         rates[v]]
    q = [e_y, e_th, e_om, rho, v]
    jacobian = sp.Matrix(f).jacobian(q)
    return sp.lambdify(q, jacobian, "numpy")


@pytest.fixture(scope="module", params=[2.0, 3.0], ids=["k1=2", "k1=3"])
def linearized(request):
    k1 = request.param
    r = linearize.robot(k1)
    p = r["point"]
    exact = np.array(reduced_model(k1)(*(p[e] for e in linearize.ERRORS)), dtype=float)
    return k1, r, exact


def test_the_error_block_matches_the_symbolic_linearization(linearized):
    k1, r, exact = linearized
    if k1 == 3.0:
        got, want = (np.sort(np.linalg.eigvals(m).real) for m in (r["G"], exact))
        assert np.all(np.abs(np.linalg.eigvals(exact).imag) < 1e-12), "distinct real roots"
        assert np.all(np.abs(got - want) <= AGREE * np.maximum(1.0, np.abs(want))), (got, want)
        # two of them are the outer loop's s^2 + 3 s + 1 only when rho_hat = 1/a; here
        # rho_hat converged elsewhere and the inner loop couples in
        assert abs(r["point"]["rho_hat"] - 0.2) > 0.1
    got, want = np.poly(r["G"]), np.poly(exact)
    assert np.all(np.abs(got - want) <= AGREE * np.maximum(1.0, np.abs(want))), (got, want)
    # the speed loop's pole -k_v is one of them, and rho_hat's 0 (any estimate is an
    # equilibrium once the errors vanish)
    eig = np.linalg.eigvals(r["G"])
    assert np.min(np.abs(eig + K_V)) < AGREE and np.min(np.abs(eig)) < AGREE


def test_the_operating_point_is_converged_on_the_circle(linearized):
    _, r, _ = linearized
    p = r["point"]
    assert max(abs(p["e_y"]), abs(p["e_theta"]), abs(p["e_omega"])) < 1e-8
    assert r["omega"] == pytest.approx(V_REF / RADIUS, rel=1e-9)


def test_the_plant_about_a_straight_run_has_the_yaw_pole_and_eq5_gains():
    p = linearize.plant(v0=1.0, c=0.05)
    eig = np.sort(np.linalg.eigvals(p.A).real)
    assert eig[0] == pytest.approx(-M * 0.05 * 1.0 / J, rel=1e-12)
    assert np.all(np.abs(eig[1:]) < 1e-12)
    # (v', omega') = W phi'' with W of eq. (5): the torques' gains 1/(m r) and b/(2 r J)
    W = np.array([[R_WHEEL / 2, R_WHEEL / 2], [R_WHEEL / B, -R_WHEEL / B]])
    body = W @ p.B[3:5]
    want = np.array([[1 / (M * R_WHEEL)] * 2, [B / (2 * R_WHEEL * J), -B / (2 * R_WHEEL * J)]])
    assert np.allclose(body, want, rtol=1e-12, atol=1e-12)


def test_the_example_prints_the_tables(tmp_path):
    import subprocess
    import sys

    from paths import EXAMPLES
    proc = subprocess.run([sys.executable, str(EXAMPLES / "linearize.py")], capture_output=True,
                          text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "eigenvalues of the error block" in proc.stdout
    assert "the yaw pole -m c v / J = -0.9" in proc.stdout
    assert list(tmp_path.iterdir()) == [], "it writes nothing"
