"""The coupling-adaptive controller (the book's "Beyond the paper") on the built FMUs: against
an independent scipy solution of the extended loop on the body-frame plant
(reference.coupled_solution), the steady lateral error it removes, its Lyapunov function,
the paper's law left untouched when it is off, and the split co-simulation."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import simpson

import reference
from cosim_master import deviation, simulate_coupled, simulate_monolithic
from paths import FMUS as FMUS_DIR

ROBOT = str(FMUS_DIR
            / "DiffDriveRobot.fmu")
COMPARED = ("e_y", "e_theta", "v", "omega", "rho_hat", "beta_hat", "mu_hat")
M, B, R = 9.0, 0.5, 0.1


def run(step=0.01, stop=20.0, **start):
    return simulate_fmu(ROBOT, stop_time=stop, step_size=step, output_interval=step,
                        start_values=start)


@pytest.mark.parametrize("c, m_nom, adapt", [(0.1, None, True), (0.05, 10.0, True),
                                             (0.05, None, False)])
def test_trajectories_match_an_independent_scipy_solution_of_the_extended_loop(c, m_nom, adapt):
    start = {"c": c, "adapt_coupling": adapt}
    if m_nom is not None:
        start["m_nom"] = m_nom
    res = run(**start)
    ref = reference.coupled_solution(res["time"], c=c, m_nom=m_nom, adapt=adapt)
    for name in COMPARED:
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-7, f"{name}: {dev:.3e}"
    assert np.ptp(res["v"]) > 1e-3, "with c != 0 the speed is not held at v_ref"


@pytest.mark.parametrize("J", [0.25, 0.5, 1.0])
def test_steady_lateral_error_is_below_a_millimetre_for_offsets_up_to_10_cm(J):
    for c in (0.0, 0.02, 0.05, 0.1):
        res = run(J=J, c=c, adapt_coupling=True, m_nom=10.0)
        late = res["time"] >= 15.0
        steady = np.max(np.abs(res["e_y"][late]))
        assert steady < 1e-3, f"J = {J}, c = {c}: max |e_y| over [15, 20] s = {steady:.2e}"
        paper = run(J=J, c=c, m_nom=10.0)
        if c >= 0.05:
            assert np.max(np.abs(paper["e_y"][late])) > 10 * steady, "the paper's law keeps it"


def test_estimates_converge_to_the_true_coupling_parameters():
    c = 0.1
    res = run(stop=60.0, c=c, adapt_coupling=True)
    assert res["beta_hat"][-1] == pytest.approx(2 * R * M * c / B, rel=1e-3)
    assert res["mu_hat"][-1] == pytest.approx(M * c, rel=1e-3)


def test_lyapunov_function_of_the_extension_never_increases():
    """V = e_omega^2/2 + e_v^2/2 + a rho~^2/(2 gamma_rho) + a beta~^2/(2 gamma_beta)
    + mu~^2/(2 m gamma_mu), with m_nom = m, has V' = -k2 e_omega^2 - k_v e_v^2."""
    c, J, gamma_rho, gamma_beta, gamma_mu, k2, k_v = 0.1, 0.5, 2.0, 10.0, 200.0, 2.0, 5.0
    res = run(step=1e-3, c=c, adapt_coupling=True)
    a = B / (2 * R * J)
    e_v = res["v"] - 1.0
    v = (0.5 * res["e_omega"] ** 2 + 0.5 * e_v ** 2
         + a * (1 / a - res["rho_hat"]) ** 2 / (2 * gamma_rho)
         + a * (2 * R * M * c / B - res["beta_hat"]) ** 2 / (2 * gamma_beta)
         + (M * c - res["mu_hat"]) ** 2 / (2 * M * gamma_mu))
    increase = np.max(np.diff(v))
    assert increase <= 1e-12, f"V rose by {increase:.3e}"
    dissipated = simpson(k2 * res["e_omega"] ** 2 + k_v * e_v ** 2, x=res["time"])
    assert v[0] - v[-1] == pytest.approx(dissipated, rel=1e-6)
    assert v[0] - v[-1] > 0.1 * v[0], "and it does fall"


def test_without_adapt_coupling_the_papers_law_is_untouched():
    """The extension's gains and initial estimates change nothing while it is off (bit for
    bit), the estimates are held; and the extension with zero gains and estimates is the
    paper's law, bit for bit under RK4."""
    names = ("x", "y", "theta", "e_y", "e_omega", "rho_hat", "tau1", "tau2")
    paper = run(c=0.05)
    ignored = run(c=0.05, gamma_beta=50.0, gamma_mu=7.0, beta_hat_0=0.3, mu_hat_0=0.2)
    for name in names:
        assert np.array_equal(paper[name], ignored[name]), name
    assert np.all(ignored["beta_hat"] == 0.3) and np.all(ignored["mu_hat"] == 0.2)
    rk4 = run(c=0.05, solver=0)
    zero = run(c=0.05, solver=0, adapt_coupling=True, gamma_beta=0.0, gamma_mu=0.0)
    for name in names:
        assert np.array_equal(rk4[name], zero[name]), name


def test_split_co_simulation_converges_to_the_monolith_with_the_extension():
    """As without the extension (tests/test_cosim.py): the pose within 5e-4 at 1 ms, and
    every deviation, the estimates' too, halves with the step (the controller samples)."""
    start = {"c": 0.05, "adapt_coupling": True}
    runs = [(simulate_coupled(h, start=start), simulate_monolithic(h, start=start))
            for h in (0.004, 0.002, 0.001)]
    for names, at_1ms in ((("x", "y", "e_y", "e_theta"), 5e-4), (("beta_hat", "mu_hat"), 3e-3)):
        devs = [deviation(coupled, mono, names=names) for coupled, mono in runs]
        assert devs[-1] <= at_1ms, (names, devs)
        for coarse, fine in zip(devs, devs[1:]):
            assert 1.7 < coarse / fine < 2.3, (names, devs)
    coupled = runs[-1][0]
    assert np.max(np.abs(coupled["e_y"][coupled["time"] >= 15.0])) < 1e-3
