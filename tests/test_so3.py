import numpy as np
import pytest
from scipy import stats

from attsync_verify.core import so3
from attsync_verify.errors import NotSO3Error, ShapeError

AXIS = np.array([1.0, -2.0, 3.0]) / np.sqrt(14.0)


def test_hat_is_cross_product_and_vee_inverts_it():
    rng = np.random.default_rng(0)
    w, v = rng.standard_normal((2, 10, 3))
    np.testing.assert_allclose(so3.hat(w) @ v[..., None], np.cross(w, v)[..., None], atol=1e-15)
    np.testing.assert_array_equal(so3.vee(so3.hat(w)), w)


def test_skew_vee_is_sin_theta_axis_and_phi_is_one_minus_cos():
    for theta in (0.0, 0.3, 1.5, 2.9, np.pi):
        R = so3.exp(theta * AXIS)
        np.testing.assert_allclose(so3.skew_vee(R), np.sin(theta) * AXIS, atol=1e-15)
        assert so3.phi(R) == pytest.approx(1 - np.cos(theta), abs=1e-15)


def test_skew_is_antisymmetric_part():
    A = np.arange(9.0).reshape(3, 3)
    np.testing.assert_array_equal(so3.skew(A), (A - A.T) / 2)


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-9, 1e-7, 1e-6, 1e-3, 0.5, 1.0, np.pi / 2, 2.0, 3.0,
                                   np.pi - 1e-3, np.pi - 1e-6, np.pi - 1e-7, np.pi - 1e-9, np.pi])
def test_exp_log_round_trip_near_zero_and_pi(theta):
    v = theta * AXIS
    R = so3.exp(v)
    assert so3.orthogonality_error(R) <= 8 * np.finfo(float).eps  # a few ulps
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    back = so3.log(R)
    if theta == np.pi:  # antipodal ambiguity: +-pi n are the same rotation
        np.testing.assert_allclose(np.abs(back), np.abs(v), atol=1e-14)
    else:
        np.testing.assert_allclose(back, v, atol=2e-15 * max(1.0, theta), rtol=0)
    assert so3.angle(R) == pytest.approx(theta, abs=2e-15)


def test_exp_matches_matrix_exponential():
    from scipy.linalg import expm

    rng = np.random.default_rng(1)
    v = rng.standard_normal((20, 3))
    np.testing.assert_allclose(so3.exp(v), np.stack([expm(so3.hat(x)) for x in v]), atol=1e-13)


def test_log_round_trip_on_random_rotations_batched():
    R = so3.random_rotations(2, (7, 11))
    assert R.shape == (7, 11, 3, 3)
    np.testing.assert_allclose(so3.exp(so3.log(R)), R, atol=1e-14)


def test_quaternion_round_trip():
    R = so3.random_rotations(3, (50,))
    np.testing.assert_allclose(so3.from_quaternion(so3.as_quaternion(R)), R, atol=1e-14)


def test_haar_sampling_is_uniform():
    """Haar measure: angle CDF (theta - sin theta)/pi, axis uniform on the sphere, and
    R e_z uniform on the sphere (z-coordinate uniform on [-1, 1]). KS tests at 1e-3."""
    R = so3.random_rotations(np.random.default_rng(2024), (20000,))
    theta = so3.angle(R)
    assert stats.kstest(theta, lambda x: (x - np.sin(x)) / np.pi).pvalue > 1e-3
    axis = so3.log(R) / theta[:, None]
    assert stats.kstest(axis[:, 2], stats.uniform(-1, 2).cdf).pvalue > 1e-3
    assert stats.kstest(R[:, 2, 2], stats.uniform(-1, 2).cdf).pvalue > 1e-3
    # and the test is sharp: angles uniform on [0, pi] (not Haar) are rejected
    bad = so3.exp(axis * np.random.default_rng(5).uniform(0, np.pi, 20000)[:, None])
    assert stats.kstest(so3.angle(bad), lambda x: (x - np.sin(x)) / np.pi).pvalue < 1e-6


def test_random_rotations_reproducible_from_seed():
    np.testing.assert_array_equal(so3.random_rotations(7, (3,)), so3.random_rotations(7, (3,)))


def test_output_shape_depends_only_on_input_shape():
    assert so3.exp(np.zeros(3)).shape == (3, 3)
    assert so3.log(np.eye(3)).shape == (3,)
    assert so3.phi(np.eye(3)).shape == ()
    assert so3.exp(np.zeros((2, 5, 3))).shape == (2, 5, 3, 3)


def test_inputs_are_not_mutated():
    R = so3.random_rotations(0, (4,))
    R0 = R.copy()
    so3.log(R), so3.skew_vee(R), so3.validate_rotations(R)
    np.testing.assert_array_equal(R, R0)


@pytest.mark.parametrize(
    "value, exc, match",
    [
        pytest.param(np.eye(3)[:2], ShapeError, r"shape \(\.\.\., 3, 3\)", id="wrong-shape"),
        pytest.param(np.diag([1.0, 1.0, -1.0]), NotSO3Error, "det -1", id="reflection"),
        pytest.param(np.diag([1.0, 1.0, 1.1]), NotSO3Error, "not orthogonal", id="not-orthogonal"),
        pytest.param(np.full((3, 3), np.nan), ShapeError, "non-finite", id="nan"),
        pytest.param(np.stack([np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, 1.0])]), NotSO3Error,
                     r"R\[2\] has det", id="batch-names-index"),
    ],
)
def test_validate_rotations_rejects(value, exc, match):
    with pytest.raises(exc, match=match):
        so3.validate_rotations(value)
