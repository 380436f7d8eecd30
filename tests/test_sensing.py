"""The sensing kernel against the plain-Python twin of Table 1, on random worlds."""

import numpy as np
import pytest
from reference import features

from swarmcore.sensing import N_FEATURES, sense

MEM = 10


def random_worlds(rng, n_ep=4, n_rob=30, n_tgt=6):
    """Robots partly clustered (so neighbourhoods are rich), some targets collected."""
    x = np.empty((n_ep, n_rob))
    y = np.empty((n_ep, n_rob))
    for e in range(n_ep):
        centre = rng.uniform(200, 800, size=2)
        half = n_rob // 2
        x[e, :half] = centre[0] + rng.normal(0, 15, half)
        y[e, :half] = centre[1] + rng.normal(0, 15, half)
        x[e, half:] = rng.uniform(0, 1000, n_rob - half)
        y[e, half:] = rng.uniform(0, 1000, n_rob - half)
    x = np.clip(x, 0, 1000)
    y = np.clip(y, 0, 1000)
    tx = np.empty((n_ep, n_tgt))
    ty = np.empty((n_ep, n_tgt))
    for e in range(n_ep):
        # one target inside the cluster, so that perceiving and reporting happen
        tx[e, 0], ty[e, 0] = x[e, 0] + 3.0, y[e, 0] - 4.0
        tx[e, 1:] = rng.uniform(0, 1000, n_tgt - 1)
        ty[e, 1:] = rng.uniform(0, 1000, n_tgt - 1)
    alive = rng.random((n_ep, n_tgt)) < 0.8
    alive[:, 0] = True
    w = {
        "x": x, "y": y,
        "vx": rng.normal(0, 3, (n_ep, n_rob)), "vy": rng.normal(0, 3, (n_ep, n_rob)),
        "state": rng.choice(np.array([-1, 0, 1], dtype=np.int8), (n_ep, n_rob)),
        "tstate": rng.integers(0, 300, (n_ep, n_rob)),
        "hist_x": np.clip(x[..., None] + rng.normal(0, 10, (n_ep, n_rob, MEM)), 0, 1000),
        "hist_y": np.clip(y[..., None] + rng.normal(0, 10, (n_ep, n_rob, MEM)), 0, 1000),
        "hist_f": rng.integers(0, 4, (n_ep, n_rob, MEM)).astype(float),  # many ties
        "hist_n": rng.integers(0, MEM + 1, (n_ep, n_rob)),
        "hist_head": rng.integers(0, MEM, (n_ep, n_rob)),
        "tx": tx, "ty": ty, "alive": alive,
        "keys": rng.integers(0, 2**63, n_ep).astype(np.uint64),
    }  # fmt: skip
    return w


def run_kernel(w, it=17, active=None):
    n_ep, n_rob = w["x"].shape
    feat = np.full((n_ep, n_rob, N_FEATURES), np.nan)
    fit = np.zeros((n_ep, n_rob))
    seen = np.zeros((n_ep, n_rob), dtype=np.int64)
    act = np.ones(n_ep, dtype=np.bool_) if active is None else active
    sense(
        w["x"], w["y"], w["vx"], w["vy"], w["state"], w["tstate"],
        w["hist_x"], w["hist_y"], w["hist_f"], w["hist_n"], w["hist_head"],
        w["tx"], w["ty"], w["alive"], w["keys"], act, it, 20.0, 20.0, 5.0, 40.0, feat, fit, seen,
    )  # fmt: skip
    return feat, fit, seen


def episode_dict(w, e):
    n_rob = w["x"].shape[1]
    hist = []
    for i in range(n_rob):
        n, head = int(w["hist_n"][e, i]), int(w["hist_head"][e, i])
        idx = [(head - n + m) % MEM for m in range(n)]  # oldest first
        hist.append(
            [(w["hist_x"][e, i, k], w["hist_y"][e, i, k], w["hist_f"][e, i, k]) for k in idx]
        )
    return {
        "x": list(w["x"][e]), "y": list(w["y"][e]), "vx": list(w["vx"][e]), "vy": list(w["vy"][e]),
        "state": list(w["state"][e]), "tstate": list(w["tstate"][e]), "hist": hist,
        "targets": list(zip(w["tx"][e], w["ty"][e], strict=True)), "alive": list(w["alive"][e]),
    }  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kernel_matches_plain_python_twin(seed):
    w = random_worlds(np.random.default_rng(seed))
    feat, _, _ = run_kernel(w, it=17)
    n_ep, n_rob, _ = feat.shape
    for e in range(n_ep):
        ep = episode_dict(w, e)
        for i in range(n_rob):
            ref = features(ep, i, w["keys"][e], 17)
            np.testing.assert_allclose(
                feat[e, i], ref, rtol=0, atol=1e-9, err_msg=f"episode {e} robot {i}"
            )


def test_rich_cases_are_exercised():
    w = random_worlds(np.random.default_rng(0))
    feat, _, seen = run_kernel(w)
    nb = feat[..., 7]
    assert nb.max() >= 5 and (nb == 0).any()
    assert (seen >= 0).any()
    reported = (feat[..., 4] == 1) & (seen < 0)
    assert reported.any(), "some robot must learn of a target from a neighbour"


def test_neighbour_set_is_exactly_the_robots_within_20(rng):
    n = 40
    x = np.full((1, n), 500.0)
    y = np.full((1, n), 500.0)
    # robot 0 at the centre; others on exact distances around the radius
    d = np.linspace(0.0, 40.0, n - 1)
    ang = rng.uniform(-np.pi, np.pi, n - 1)
    x[0, 1:] += d * np.cos(ang)
    y[0, 1:] += d * np.sin(ang)
    w = random_worlds(rng, n_ep=1, n_rob=n)
    w["x"], w["y"] = x, y
    feat, _, _ = run_kernel(w)
    dist = np.hypot(x[0, 1:] - 500.0, y[0, 1:] - 500.0)
    assert feat[0, 0, 7] == np.sum(dist <= 20.0)
    assert feat[0, 0, 8:12].sum() == feat[0, 0, 7]


def test_sector_counts_on_a_hand_worked_case():
    w = random_worlds(np.random.default_rng(3), n_ep=1, n_rob=6)
    # robot 0 at (500, 500); one neighbour up, two down, one left, none right, one too far
    w["x"][0] = [500.0, 501.0, 499.0, 500.0, 490.0, 530.0]
    w["y"][0] = [500.0, 510.0, 490.0, 485.0, 502.0, 500.0]
    feat, _, _ = run_kernel(w)
    assert list(feat[0, 0, 7:12]) == [4, 1, 2, 1, 0]


def test_inactive_episodes_are_left_untouched():
    w = random_worlds(np.random.default_rng(4), n_ep=2)
    feat, _, _ = run_kernel(w, active=np.array([True, False]))
    assert np.isfinite(feat[0]).all()
    assert np.isnan(feat[1]).all()
