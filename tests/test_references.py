"""Analytical references: flow rates, limits, the SPEC's HB bulk velocities, correlations."""

import numpy as np
import pytest
from scipy.integrate import quad

from references import laminar, paper_tables, turbulent
from pipebench.scene import Rheology, reynolds_numbers

R, D = 0.02, 0.04


def bulk(profile):
    """2 int_0^1 u(xi) xi dxi, the bulk velocity of an axisymmetric profile."""
    return 2 * quad(lambda x: float(profile(x)) * x, 0, 1, epsabs=1e-14, epsrel=1e-13, limit=200)[0]


@pytest.mark.parametrize("rheology", [
    Rheology("newtonian", 1000, 1e-3),
    Rheology("power_law", 1000, 0.02, 0.6), Rheology("power_law", 1000, 0.02, 1.4),
    Rheology("bingham", 1000, 0.2, 1.0, 5.0),
    Rheology("herschel_bulkley", 1000, 0.2, 0.6, 3.0), Rheology("herschel_bulkley", 1000, 0.2, 1.4, 3.0),
])
def test_profiles_integrate_to_U(rheology):
    U = 0.15
    got = bulk(lambda x: laminar.laminar_profile(x, rheology, U, R))
    assert abs(got / U - 1) < 1e-8, f"{rheology.kind}: bulk {got} vs U {U}"


@pytest.mark.parametrize("n, U", [(0.6, 1.328), (0.8, 0.339), (1.0, 0.151), (1.2, 0.088), (1.4, 0.060)])
def test_spec_hb_bulk_velocities_at_plug_030(n, U):
    got = laminar.hb_bulk_velocity(10.0, R, 0.2, n, 3.0)
    assert got == pytest.approx(U, abs=5e-4), f"n={n}: U={got:.4f}, SPEC {U}"
    assert laminar.hb_wall_shear_stress(got, R, 0.2, n, 3.0) == pytest.approx(10.0, rel=1e-10)


def test_hb_limits():
    xi = np.linspace(0, 1, 51)
    tw = 8.0
    # n = 1: Bingham (Buckingham-Reiner)
    assert laminar.hb_bulk_velocity(tw, R, 0.2, 1.0, 2.0) == pytest.approx(
        laminar.bingham_bulk_velocity(tw, R, 0.2, 2.0), rel=1e-12)
    # tau_y = 0: power law, whose wall stress follows the closed form
    U = laminar.hb_bulk_velocity(tw, R, 0.05, 0.7, 0.0)
    assert laminar.power_law_wall_shear_stress(U, D, 0.05, 0.7) == pytest.approx(tw, rel=1e-10)
    np.testing.assert_allclose(laminar.hb_profile(xi, R, 0.05, 0.7, 0.0, tw),
                               laminar.power_law_profile(xi, U, 0.7), rtol=1e-10, atol=1e-14)
    # tau_y = 0, n = 1: Newtonian with mu = K
    U = laminar.hb_bulk_velocity(tw, R, 0.01, 1.0, 0.0)
    np.testing.assert_allclose(laminar.hb_profile(xi, R, 0.01, 1.0, 0.0, tw),
                               laminar.newtonian_profile(xi, U), rtol=1e-10, atol=1e-14)


def test_plug_is_flat_and_at_phi():
    tw = laminar.hb_wall_shear_stress(0.152, R, 0.2, 1.0, 5.0)
    phi = 5.0 / tw
    u = laminar.hb_profile(np.array([0.0, 0.5 * phi, phi, phi + 0.05]), R, 0.2, 1.0, 5.0, tw)
    assert u[0] == u[1] == u[2] > u[3]
    assert 0.3 < phi < 0.45  # SPEC: Bingham plugs r_p/R about 0.36-0.40


def test_reynolds_definitions():
    re = reynolds_numbers(Rheology("newtonian", 1000, 1e-3), 0.025, D, 0.005)
    assert re["Re"].value == pytest.approx(1000)
    cmc = Rheology("power_law", 1000, 0.2, 0.89)
    tw = laminar.power_law_wall_shear_stress(0.056, D, 0.2, 0.89)
    assert reynolds_numbers(cmc, 0.056, D, tw)["Re"].value == pytest.approx(14, rel=0.05)


def test_seventh_power_law_bulk_and_friction_factors():
    assert bulk(lambda x: turbulent.seventh_power_profile(x, 1.0)) == pytest.approx(1.0, rel=1e-8)
    f_b = turbulent.friction_factor(12000, "blasius")
    assert f_b == pytest.approx(0.3164 / 12000**0.25, rel=1e-9)
    f_c = turbulent.friction_factor(108000, "colebrook")
    assert f_c == pytest.approx(turbulent.friction_factor(108000, "prandtl_karman"), rel=0.01)
    assert 0.017 < f_c < 0.019
    with pytest.raises(ValueError, match="allowed"):
        turbulent.friction_factor(1e4, "nope")


def test_composite_profile_is_near_the_log_law_and_bulk():
    U, Re = 2.7, 108000
    assert bulk(lambda x: turbulent.composite_profile(x, U, Re)) == pytest.approx(U, rel=1e-6)
    assert 0.0 < turbulent.wake_strength(Re) < 0.6  # pipe wakes are weak (Pi ~ 0.2-0.3)
    assert turbulent.reichardt(0.5) == pytest.approx(0.5, rel=0.02)  # viscous sublayer u+ = y+
    slope = (turbulent.reichardt(30000.0) - turbulent.reichardt(10000.0)) / np.log(3.0)
    assert slope == pytest.approx(1 / turbulent.KAPPA, rel=1e-3)  # log layer


def test_paper_tables_have_sources_and_interpretations():
    t = paper_tables()
    assert t["table3"]["single_phase"]["sph_dem"]["elements"] == 533019
    assert t["table2"]["papanastasiou_m"] == 10
    assert all({"what", "choice", "why"} <= set(i) for i in t["interpretations"])


def test_measured_profiles_interpolate_to_the_case_re():
    from references.measured import data_path, measured_profile

    if data_path() is None:
        pytest.skip("../shared/reference-data not present")
    from pipebench.binning import bin_profile

    label, curve = measured_profile(108000)
    assert "74345" in label and "144580" in label
    mean, _ = bin_profile(curve, 0.02)
    assert mean.mean() == pytest.approx(1.0, abs=0.005)  # equal-area sections: bulk velocity
    assert 1.15 < float(curve(0.0)) < 1.25  # centreline over bulk of a Re 1e5 pipe
    assert float(curve(1.0)) == 0.0
