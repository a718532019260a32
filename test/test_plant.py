"""The P15035 models against the paper's printed numbers, (3)-(4) and design facts."""

import numpy as np
from p15035_autopilot.model.plant import factored_polynomials, get_model, perturbed, PlantSimulator
from p15035_autopilot.model.surface import controllability_matrix
import pytest


def test_printed_realisation_is_the_papers(printed):
    assert printed.A[0].tolist() == [2.5391, -2.2558, 0.8478, -0.1312]
    assert np.array_equal(printed.A[1:], np.eye(4)[:3])
    assert printed.b.tolist() == [1, 0, 0, 0]
    assert printed.C.tolist() == [[0.177, -0.16, 0, 0], [-0.056, 0.07, 0, 0]]
    assert printed.tau_s == 0.2
    assert printed.is_shift_register()


def test_printed_transfer_functions_equal_3_4_to_printed_rounding(printed):
    num, den = printed.transfer_functions()
    fnum, fden = factored_polynomials()
    # A's first row is printed to 4 decimals, C to 2 or 3 significant figures.
    assert np.max(np.abs(den - fden)) <= 0.5e-4
    assert np.max(np.abs(num - fnum)) <= 0.5e-2 * 0.177
    assert np.max(np.abs(num - fnum)) > 0  # they are not the same numbers


def test_factored_model_is_exactly_3_4(factored):
    num, den = factored.transfer_functions()
    fnum, fden = factored_polynomials()
    np.testing.assert_allclose(den, fden, atol=1e-12)
    np.testing.assert_allclose(num, fnum, atol=1e-12)
    assert sorted(np.roots(den).real)[-2:] == pytest.approx([0.912, 0.9981], abs=1e-9)
    roll_zeros = np.roots(np.trim_zeros(num[0], 'f'))
    yaw_zeros = np.roots(np.trim_zeros(num[1], 'f'))
    assert sorted(roll_zeros.real) == pytest.approx([0, 0, 0.9044], abs=1e-6)
    assert sorted(yaw_zeros.real) == pytest.approx([0, 0, 1.25], abs=1e-6)


def test_design_facts(printed, factored):
    # The printed A has its slow pole at 0.99778 where (3) says 0.9981.
    assert max(printed.poles().real) == pytest.approx(0.99778, abs=1e-5)
    np.testing.assert_allclose(printed.dc_gains(), [170.0, 140.0], atol=1e-6)
    np.testing.assert_allclose(factored.dc_gains(), [196.47, 162.55], atol=0.01)
    # (A, b) controllable; (A, C) observable even from phi alone.
    assert np.linalg.matrix_rank(controllability_matrix(printed.A, printed.b)) == 4
    obs_phi = np.vstack([printed.C[0] @ np.linalg.matrix_power(printed.A, i) for i in range(4)])
    assert np.linalg.matrix_rank(obs_phi) == 4
    # yaw has the non-minimum-phase zero at 1.25.
    num, _ = printed.transfer_functions()
    assert max(np.roots(np.trim_zeros(num[1], 'f')).real) == pytest.approx(1.25, abs=1e-9)


def test_get_model_refuses_unknown_name():
    with pytest.raises(ValueError, match='unknown model'):
        get_model('p15036')


def test_perturbed_maps_continuous_poles_and_gain(printed):
    m = perturbed(printed, gain_scale=1.3, pole_scale=0.8)
    expected = np.exp(0.8 * np.log(printed.poles().astype(complex)))
    np.testing.assert_allclose(np.sort_complex(m.poles()), np.sort_complex(expected), atol=1e-9)
    # continuous-equivalent poles scale: ln(z)/T multiplied by 0.8
    s_nom = np.sort(np.log(printed.poles().astype(complex)).real / 0.2)
    s_new = np.sort(np.log(m.poles().astype(complex)).real / 0.2)
    np.testing.assert_allclose(s_new, 0.8 * s_nom, rtol=1e-9)
    assert m.b[0] == pytest.approx(1.3)
    np.testing.assert_array_equal(m.C, printed.C)
    np.testing.assert_allclose(perturbed(printed).A, printed.A, atol=1e-12)
    with pytest.raises(ValueError, match='> 0'):
        perturbed(printed, gain_scale=0)


def test_plant_step_matched_disturbance_and_seeded_noise(printed):
    sim = PlantSimulator(printed, x0=[1, 2, 3, 4], disturbance_deg=0.5, noise_deg=0.1, seed=7)
    x = sim.x.copy()
    sim.advance(1.0)
    np.testing.assert_allclose(sim.x, printed.A @ x + printed.b * 1.5)
    a = PlantSimulator(printed, noise_deg=0.1, seed=7)
    b = PlantSimulator(printed, noise_deg=0.1, seed=7)
    ya = np.array([a.measure() for _ in range(200)])
    yb = np.array([b.measure() for _ in range(200)])
    np.testing.assert_array_equal(ya, yb)
    assert np.std(ya) == pytest.approx(0.1, rel=0.15)
    with pytest.raises(ValueError, match='4 entries'):
        PlantSimulator(printed, x0=[1, 2])
