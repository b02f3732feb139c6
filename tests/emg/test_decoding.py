"""Decoding held-out synthetic sessions (issue 7: per-axis R² ≥ 0.8, ≤ 1 % false activations
at rest), the fast GP predictor against scikit-learn's kernels, and the interface the rest of
sctkit uses (SemgInterface, SemgUser)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sctkit.emg.decoder import Decoder
from sctkit.emg.features import OnlineFeatures, remove_bias
from sctkit.emg.metrics import evaluate
from sctkit.emg.signals import Person, free_session, training_session
from sctkit.emg.source import SemgInterface, SemgUser, trained
from sctkit.emg.training import binary_search_threshold, gp_kernel


@pytest.fixture(scope="module")
def person() -> Person:
    return Person.synthetic(8, 0)


@pytest.fixture(scope="module")
def decoder() -> Decoder:
    return trained(8, 0).decoder  # the same cached decoder SemgInterface(seed=0) uses


def test_held_out_training_session(person: Person, decoder: Decoder) -> None:
    """A new recording of the same protocol (other noise, drift, efforts)."""
    e = evaluate(decoder, training_session(person, seed=11))
    assert min(e.r2) >= 0.8, e
    assert e.false_activation_rate <= 0.01, e
    assert e.rest_samples > 20_000
    assert e.direction_accuracy >= 0.95, e
    assert e.trigger_impulses == 5
    assert e.trigger_recall == 1.0 and e.trigger_precision >= 0.8, e


def test_held_out_free_session_with_combined_directions(person: Person, decoder: Decoder) -> None:
    """Commands never trained as such (mixtures of axes) decode too."""
    e = evaluate(decoder, free_session(person, seed=12, duration=40.0))
    assert min(e.r2) >= 0.8, e
    assert e.false_activation_rate <= 0.01, e


def test_the_first_cycle_is_held_out_and_decodes() -> None:
    result = trained(8, 0)
    assert result.samples["+x"] == 3 * 2000  # cycles 2-4, 2000 samples above θ each
    assert result.decoder.threshold == pytest.approx(1.5 * result.threshold_star)


def test_step_equals_batch_prediction(person: Person, decoder: Decoder) -> None:
    s = free_session(person, seed=13, duration=10.0)
    f = OnlineFeatures(8, decoder.eps).push(remove_bias(s.counts, decoder.bias))
    batch = decoder.predict(f)
    for k in range(200, len(f), 97):
        u, trig, active = decoder.step(f[k])
        assert active == batch.active[k] and trig == batch.trigger[k]
        np.testing.assert_allclose(u, batch.u[k], atol=1e-12)


def test_fast_predictor_equals_scikit_learn(person: Person, decoder: Decoder) -> None:
    """``k(z, Z_M) @ α`` with the folded linear part equals scikit-learn's own kernel."""
    result = trained(8, 0)
    s = free_session(person, seed=14, duration=5.0)
    f = OnlineFeatures(8, decoder.eps).push(remove_bias(s.counts, decoder.bias))[::50]
    z = (f - decoder.mean) / decoder.scale
    ours = decoder.gp_mean(f)
    dim = z.shape[1]
    for i, h in enumerate(result.hyperparameters):
        k = gp_kernel(dim, h, fixed=True)
        alpha = decoder.alpha[i] / h["rbf_variance"]
        theirs = k.k1(z, decoder.inducing) @ alpha  # without the white noise term
        np.testing.assert_allclose(ours[:, i], theirs, rtol=1e-9, atol=1e-9)


def test_fitted_alpha_is_scikit_learns() -> None:
    """The conditioning step itself, on a small problem: our fold of a fixed-kernel fit
    predicts what GaussianProcessRegressor.predict does."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    from sctkit.emg.training import _fit_gps

    rng = np.random.default_rng(0)
    z = rng.normal(size=(120, 5))
    y = np.column_stack([np.tanh(z[:, 0]), z[:, 1] * 0.3, np.sin(z[:, 2])])
    pick = np.arange(0, 120, 2)
    length, _, alpha, lin_w, lin_b, hyper = _fit_gps(z, y, pick, pick[:30])
    zq = rng.normal(size=(7, 5))
    for i in range(3):
        gp = GaussianProcessRegressor(gp_kernel(5, hyper[i], fixed=True), optimizer=None)
        expected = gp.fit(z[pick], y[pick, i]).predict(zq)
        d2 = ((zq[:, None, :] - z[pick][None]) ** 2).sum(axis=2)
        ours = np.exp(-0.5 * d2 / length[i] ** 2) @ alpha[i] + zq @ lin_w[i] + lin_b[i]
        np.testing.assert_allclose(ours, expected, rtol=1e-8, atol=1e-10)


def test_binary_search_threshold() -> None:
    a = np.arange(1000, dtype=float)
    theta = binary_search_threshold(a, 0.01)
    assert np.mean(a > theta) <= 0.01 and np.mean(a > theta - 1e-3) > 0.01 - 1e-9
    assert binary_search_threshold(np.zeros(10), 0.01) == 0.0


def test_decoder_file_round_trip(tmp_path: Path, decoder: Decoder) -> None:
    path = tmp_path / "d.npz"
    decoder.save(path)
    back = Decoder.load(path)
    f = decoder.mean + 0.7 * decoder.scale
    assert back.channels == decoder.channels and back.threshold == decoder.threshold
    np.testing.assert_array_equal(back.step(f)[0], decoder.step(f)[0])


def test_a_decoder_file_with_inconsistent_arrays_is_refused(
    tmp_path: Path, decoder: Decoder
) -> None:
    from sctkit.errors import UsageError

    path = tmp_path / "d.npz"
    decoder.save(path)
    with np.load(path) as z:
        arrays = dict(z)
    arrays["bias"] = arrays["bias"][:3]
    np.savez(path, **arrays)
    with pytest.raises(UsageError, match=r"bias has shape \(3,\), 8 channels need \(8,\)"):
        Decoder.load(path)


# -- the interface -----------------------------------------------------------------------------


def _hold(
    iface: SemgInterface, u: list[float], trigger: bool = False, steps: int = 12
) -> list[tuple[np.ndarray, bool]]:
    return [iface.decode(np.array(u), trigger, 0.0) for _ in range(steps)]


def test_interface_decodes_the_intended_command() -> None:
    iface = SemgInterface(seed=0)
    rest = _hold(iface, [0, 0, 0])
    assert all(np.all(u == 0) and not t for u, t in rest)  # below threshold: hold still
    assert not iface.status.active
    for axis in range(3):
        for sign in (1.0, -1.0):
            want = np.zeros(3)
            want[axis] = 0.8 * sign
            got = np.mean([u for u, _ in _hold(iface, list(want))[4:]], axis=0)
            assert abs(got[axis] - want[axis]) < 0.2, (want, got)
            assert np.all(np.abs(np.delete(got, axis)) < 0.15), (want, got)
    mixed = np.mean([u for u, _ in _hold(iface, [0.6, 0.0, 0.6])[4:]], axis=0)
    assert mixed[0] > 0.3 and mixed[2] > 0.3
    _hold(iface, [0, 0, 0])
    assert any(t for _, t in _hold(iface, [0, 0, 0], trigger=True, steps=8))
    assert not any(t for _, t in _hold(iface, [0, 0, 0])[6:])


def test_hybrid_takes_x_y_from_the_joystick_and_z_from_semg() -> None:
    iface = SemgInterface(hybrid=True, seed=0)
    for u, _ in _hold(iface, [0.5, -0.3, 0.0])[4:]:
        assert u[0] == 0.5 and u[1] == -0.3
        assert abs(u[2]) < 0.15  # joystick work is zero for z
    z = np.mean([u[2] for u, _ in _hold(iface, [0.2, 0.4, -0.7])[4:]])
    assert z == pytest.approx(-0.7, abs=0.2)


def test_semg_user_is_a_source_for_the_simulation() -> None:
    from sctkit.run.person import USER_MODELS, Intent, SimulatedUser

    iface = SemgInterface(seed=0)
    for n in (2, 3):
        user = SemgUser(SimulatedUser(USER_MODELS["ideal"], n, 1 / 30, seed=0), iface)
        assert user.model is USER_MODELS["ideal"]
        outs = [user.command(Intent(np.eye(n)[0]), k / 30) for k in range(12)]
        u, trig = outs[-1]
        assert u.shape == (n,) and not trig
        assert u[0] > 0.6


def test_interface_arguments_are_checked() -> None:
    from sctkit.errors import UsageError

    with pytest.raises(UsageError, match="n_channels"):
        SemgInterface(n_channels=9)
    with pytest.raises(UsageError, match="dt"):
        SemgInterface(dt=0.0)
    with pytest.raises(UsageError, match="seed must be an integer >= 0, got -1"):
        SemgInterface(seed=-1)


def test_the_emg_package_imports_no_simulator() -> None:
    code = (
        "import sys, sctkit.emg.source, sctkit.cli.emg_command; "
        "bad = [m for m in ('mujoco', 'pinocchio', 'viser') if m in sys.modules]; "
        "sys.exit(1 if bad else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
