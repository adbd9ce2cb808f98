"""Checkpoints between Rust and PyTorch: a Rust checkpoint in a torch Sequential gives the
Rust values on 1 000 states, and a Sequential written from torch loads back into Rust."""

from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import pongsearch  # noqa: E402
from pongsearch import torch_io  # noqa: E402

REPO = Path(__file__).resolve().parents[3]


def _states(env_name, n, seed=0):
    env = pongsearch.PongEnv(env_name)
    rng = np.random.default_rng(seed)
    rows = []
    obs, _ = env.reset(seed=seed)
    while len(rows) < n:
        rows.append(obs)
        obs, _, term, trunc, _ = env.step(int(rng.integers(0, env.action_space.n)))
        if term or trunc:
            obs, _ = env.reset(seed=int(rng.integers(0, 2**32)))
    return np.stack(rows)


@pytest.fixture(scope="module")
def rust_dvn(tmp_path_factory):
    out = tmp_path_factory.mktemp("dvn")
    run = pongsearch.train_dvn("small", out, episodes=4, batch=32, replay=1000, eval_episodes=1)
    return f"{run}/model.safetensors"


def test_a_rust_checkpoint_in_torch_gives_the_rust_values(rust_dvn):
    obs = _states("small", 1000)
    model = torch_io.to_torch(rust_dvn)
    with torch.no_grad():
        got = model(torch.from_numpy(obs)).numpy()
    want = pongsearch.values(rust_dvn, obs)
    assert got.shape == want.shape == (1000, 1)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_a_trained_checkpoint_in_torch_agrees_to_float32_rounding():
    # A net trained to values near 100 (the full run's thesis DVN): torch sums in another order,
    # so the two agree to a few float32 ulps of the largest value, not to 1e-6 absolute.
    path = str(REPO / "docs/full/models/dvn-best.safetensors")
    obs = _states("small", 1000)
    with torch.no_grad():
        got = torch_io.to_torch(path)(torch.from_numpy(obs)).numpy()
    want = pongsearch.values(path, obs)
    scale = np.abs(want).max()
    assert scale > 50
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-6 * scale)


def test_a_torch_sequential_loads_back_into_rust(tmp_path):
    torch.manual_seed(0)
    seq = torch.nn.Sequential(
        torch.nn.Linear(6, 32), torch.nn.ReLU(), torch.nn.Linear(32, 16), torch.nn.ReLU(), torch.nn.Linear(16, 1)
    )
    path = tmp_path / "from_torch.safetensors"
    torch_io.from_torch(seq, path, env="double", kind="dvn")
    obs = _states("double", 200)
    back = torch_io.to_torch(path)
    with torch.no_grad():
        got = back(torch.from_numpy(obs)).numpy()
    want = pongsearch.values(path, obs)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    # The Rust agents search with it.
    agent = pongsearch.Agent("mcts-dvn:budget=30iters", model=path, env="double")
    assert 0 <= agent.act(obs[0]) < 9


def test_a_pixel_cnn_is_the_same_net_in_rust_and_pytorch(tmp_path):
    """A PyTorch CNN written for Rust gives the same values there, and reads back as it was."""
    from pongsearch import torch_io

    torch.manual_seed(0)
    model = torch.nn.Sequential(
        torch.nn.Conv2d(4, 16, 8, stride=4), torch.nn.ReLU(),
        torch.nn.Conv2d(16, 32, 4, stride=2), torch.nn.ReLU(),
        torch.nn.Flatten(), torch.nn.Linear(32 * 4 * 10, 64), torch.nn.ReLU(), torch.nn.Linear(64, 1),
    )
    path = tmp_path / "cnn.safetensors"
    torch_io.cnn_from_torch(model, path, (4, 46, 95))
    env = pongsearch.PongEnv("small", obs_type="pixels")
    frames = []
    obs, _ = env.reset(seed=3)
    for _ in range(6):
        frames.append(obs.astype(np.float32) / 255.0)
        obs, *_ = env.step(2)
    x = np.stack(frames)
    with torch.no_grad():
        want = model(torch.from_numpy(x)).numpy()
        back = torch_io.cnn_to_torch(path)(torch.from_numpy(x)).numpy()
    got = pongsearch._native.cnn_values(str(path), x)
    assert got.shape == (6, 1)
    assert np.abs(got - want).max() < 1e-5 * max(1.0, np.abs(want).max())
    assert np.array_equal(back, want)
    with pytest.raises(ValueError, match="padded|unpadded"):
        torch_io.cnn_from_torch(torch.nn.Sequential(torch.nn.Conv2d(4, 2, 3, padding=1)), path, (4, 46, 95))
