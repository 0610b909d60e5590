"""nav4d.spacetime against closed forms and the algebra the paper's equations must obey."""

import math

import numpy as np
import pytest

import nav4d
from nav4d import spacetime as st

ETA = np.diag([1.0, -1.0, -1.0, -1.0])


def test_lorentz_factor_closed_form_for_speeds_and_vectors():
    for beta in (0.0, 0.1, 0.5, 0.9, 0.999999):
        b = (beta * 3.0) / 3.0  # the speed's own beta
        assert st.lorentz_factor(beta * 3.0, 3.0) == pytest.approx(1.0 / math.sqrt((1.0 - b) * (1.0 + b)), rel=1e-14)
    assert st.lorentz_factor([0.3, 0.4, 0.0], 1.0) == pytest.approx(1.0 / math.sqrt(0.75), rel=1e-14)
    # Gamma - 1 keeps its precision where 1/sqrt(1 - b^2) - 1 rounds to zero.
    assert st.lorentz_factor_minus_one(1e-9, 1.0) == pytest.approx(0.5e-18, rel=1e-9)


def test_superluminal_speeds_raise_with_speed_and_c():
    with pytest.raises(nav4d.SuperluminalError) as e:
        st.lorentz_factor(1.0, 1.0)
    assert e.value.speed == 1.0 and e.value.c == 1.0
    assert "c = 1" in str(e.value)
    assert isinstance(e.value, nav4d.InvalidArgument) and isinstance(e.value, ValueError)
    with pytest.raises(nav4d.InvalidArgument):
        st.lorentz_factor(float("nan"), 1.0)
    with pytest.raises(nav4d.InvalidArgument):
        st.boost([0.1, 0.2], 1.0)  # two components


def test_boost_preserves_the_metric_and_is_identity_at_rest():
    assert np.array_equal(st.boost([0.0, 0.0, 0.0], 1.0), np.eye(4))
    lam = st.boost([0.3, -0.2, 0.5], 1.0)
    np.testing.assert_allclose(lam.T @ ETA @ lam, ETA, atol=1e-12)
    np.testing.assert_array_equal(st.minkowski_metric(), ETA)
    # The boost takes the four-velocity of its own frame to rest.
    v = np.array([0.3, -0.2, 0.5])
    g = st.lorentz_factor(v, 1.0)
    u = lam @ np.concatenate([[g], g * v])
    np.testing.assert_allclose(u, [1.0, 0.0, 0.0, 0.0], atol=1e-12)


def test_four_vector_and_interval():
    chi = st.four_vector(2.0, [1.0, 2.0, 3.0], 3.0)
    np.testing.assert_array_equal(chi, [6.0, 1.0, 2.0, 3.0])
    assert st.interval(chi) == pytest.approx(36.0 - 14.0)


def test_rotations_compose_and_split_back_into_their_angles():
    angles = [0.3, -0.4, 0.5, 0.1, -0.2, 0.25]
    r6 = st.rotation6(angles)
    np.testing.assert_allclose(r6 @ r6.T, np.eye(4), atol=1e-14)
    assert np.linalg.det(r6) == pytest.approx(1.0)
    expected = (st.rot_zeta_z(0.1) @ st.rot_zeta_y(-0.2) @ st.rot_zeta_x(0.25) @ st.rot_xy(0.3) @ st.rot_xz(-0.4)
                @ st.rot_yz(0.5))
    np.testing.assert_allclose(r6, expected, atol=1e-15)
    back = st.angles6(r6)
    np.testing.assert_allclose([back[k] for k in ("psi", "theta", "phi", "psi_p", "theta_p", "phi_p")], angles,
                               atol=1e-12)
    # R_xy(psi) is a yaw: x' = cos x - sin y on (zeta, x, y, z).
    np.testing.assert_allclose(st.rot_xy(math.pi / 2) @ [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], atol=1e-15)


def test_spacetime_pose_round_trips_and_composes():
    a = st.SpacetimePose([1.0, 2.0, 3.0, 4.0], [0.1, 0.2, 0.3, 0.01, 0.02, 0.03])
    b = st.SpacetimePose([0.5, -1.0, 0.0, 2.0], [-0.3, 0.1, 0.0, 0.0, 0.05, 0.0])
    m = a.matrix()
    assert m.shape == (5, 5)
    np.testing.assert_allclose(st.SpacetimePose.from_matrix(m).matrix(), m, atol=1e-14)
    np.testing.assert_allclose((a * b).matrix(), a.matrix() @ b.matrix(), atol=1e-13)
    np.testing.assert_allclose((a * a.inverse()).matrix(), np.eye(5), atol=1e-13)
    chi = np.array([1.0, 0.2, -0.3, 0.4])
    np.testing.assert_allclose(a.act(chi), a.rotation @ chi + a.translation, atol=1e-14)
    np.testing.assert_allclose(a.act(b.act(chi)), (a * b).act(chi), atol=1e-13)
    assert a.se3().shape == (4, 4)
    with pytest.raises(nav4d.InvalidArgument):
        st.SpacetimePose.from_matrix(np.ones((5, 5)))
    with pytest.raises(nav4d.InvalidArgument, match="expected a 5x5"):
        st.SpacetimePose.from_matrix(np.eye(4))


def test_tau_readings():
    assert st.tau_gamma([0.6, 0.0, 0.0], 1.0) == pytest.approx(1.25)
    assert st.tau_gamma([0.6, 0.0, 0.0], 1.0, "gamma-1") == pytest.approx(0.25)
    with pytest.raises(nav4d.InvalidArgument, match="gamma or gamma-1"):
        st.tau_gamma([0.6, 0.0, 0.0], 1.0, "gama")
