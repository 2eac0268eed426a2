"""Tests of cracklib.tactile.models and the classification scores of cracklib.metrics."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cracklib import metrics, tactile
from cracklib.pipeline import cache, evaluate
from cracklib.tactile import models

torch = pytest.importorskip("torch")

SIZE = 16  # px: small images keep the CNN tests fast


def toy_images(n_per_class, *, n_channels=2, seed=0):
    """Trivially separable images: cracks bright, no-cracks dark."""
    rng = np.random.default_rng(seed)
    y = np.r_[np.ones(n_per_class, int), np.zeros(n_per_class, int)]
    base = np.where(y == 1, 0.8, 0.2)[:, None, None, None]
    x = base + 0.05 * rng.normal(size=(2 * n_per_class, n_channels, SIZE, SIZE))
    return x.astype(np.float32), y


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """One torch thread: tiny tensors gain nothing from two, and lose much on a busy machine."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


@pytest.fixture(scope="module")
def tiny_net(one_thread):
    x, y = toy_images(4)
    return tactile.fit_cnn(x, y, epochs=2, batch_size=4, seed=0, device="cpu"), x


# ---------------------------------------------------------------------------
# Import and shapes
# ---------------------------------------------------------------------------
def test_import_does_not_load_torch():
    code = (
        "import sys, cracklib.tactile.models, cracklib.pipeline.evaluate; "
        "print('torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("n_features", [0, 5])
@pytest.mark.parametrize("n_channels", [2, 8])
def test_network_output_shape(n_channels, n_features):
    net = tactile.torch_modules().CrackCNN(
        n_channels,
        n_features=n_features,
        image_shape=(SIZE, SIZE + 4),
        generator=torch.Generator(),
    )
    feats = torch.zeros(3, n_features) if n_features else None
    assert net(torch.rand(3, n_channels, SIZE, SIZE + 4), feats).shape == (3, 2)


def test_paper_architecture():
    net = tactile.torch_modules().CrackCNN(2, generator=torch.Generator())
    assert [type(m).__name__ for m in net.blocks] == ["ConvBlock"] * 3
    convs = [b.conv for b in net.blocks]
    assert [c.out_channels for c in convs] == [16, 32, 64]
    assert all(c.kernel_size == (3, 3) and c.padding == (1, 1) for c in convs)
    norms = [b.norm for b in net.blocks]
    assert all(n.eps == 1e-3 and n.momentum == 0.01 for n in norms)  # Keras' constants
    assert net.head.in_features == 64 * 18 * 18 and net.head.out_features == 2


# ---------------------------------------------------------------------------
# The fused block (ReLU -> batch norm -> dropout -> max pool in two passes)
# ---------------------------------------------------------------------------
def _block_pair(cin, cout, *, seed=5):
    """A fused block and a reference one (torch's layers) with the same weights."""
    nets = tactile.torch_modules()
    ref = nets.ConvBlock(cin, cout, generator=torch.Generator().manual_seed(seed), fused=False)
    with torch.no_grad():  # batch-norm scale and shift away from 1 and 0
        ref.norm.weight.uniform_(0.5, 1.5, generator=torch.Generator().manual_seed(1))
        ref.norm.bias.uniform_(-0.3, 0.3, generator=torch.Generator().manual_seed(2))
    fused = nets.ConvBlock(cin, cout, generator=torch.Generator().manual_seed(seed))
    fused.load_state_dict(ref.state_dict())
    return ref, fused


def _run_block(block, x, g, dtype=torch.float32):
    block = block.to(dtype).train()
    xi = x.to(dtype).contiguous(memory_format=torch.channels_last).requires_grad_()
    out = block(xi)
    params = [block.conv.weight, block.conv.bias, block.norm.weight, block.norm.bias]
    grads = torch.autograd.grad(out, [xi, *params], g.to(dtype))
    stats = [block.norm.running_mean, block.norm.running_var]
    return [t.detach().double() for t in (out, *grads, *stats)]


@pytest.mark.parametrize(("cin", "cout", "h", "w"), [(2, 16, 30, 30), (16, 32, 15, 15),
                                                     (3, 8, 9, 12), (4, 5, 7, 6)])  # fmt: skip
def test_fused_block_is_the_paper_block_to_float_rounding(cin, cout, h, w):
    """Output, every gradient and the running statistics against torch's layers in float64.

    Odd sizes leave a last row or column out of every pooling window (it still counts in the
    batch statistics); both generators draw the same dropout words.
    """
    rng = np.random.default_rng(0)
    x = torch.from_numpy(rng.normal(size=(3, cin, h, w)).astype(np.float32))
    ref, fused = _block_pair(cin, cout)
    g = torch.from_numpy(rng.normal(size=(3, cout, h // 2, w // 2)).astype(np.float32))
    want = _run_block(ref, x, g, torch.float64)
    got = _run_block(fused, x, g)
    names = ["output", "d input", "d conv weight", "d conv bias", "d gamma", "d beta",
             "running mean", "running var"]  # fmt: skip
    for name, a, b in zip(names, got, want, strict=True):
        scale = float(b.abs().max()) or 1.0
        assert float((a - b).abs().max()) <= 2e-5 * scale, name
    assert got[0].shape == (3, cout, h // 2, w // 2)
    assert int(fused.norm.num_batches_tracked) == 1


def test_fused_block_uses_the_bit_dropout_mask():
    """Where the dropout drops an element it cannot win its window: with every pre-activation
    positive and beta large, each pooled value is twice a kept element's batch-norm output."""
    nets = tactile.torch_modules()
    blk = nets.ConvBlock(1, 8, generator=torch.Generator().manual_seed(0)).train()
    with torch.no_grad():
        blk.conv.weight.zero_()
        blk.conv.weight[:, 0, 1, 1] = 1.0  # the identity on every channel
        blk.norm.bias.fill_(10.0)
    x = torch.rand(2, 1, 8, 8) + 1.0
    out = blk(x)
    words = torch.empty(2 * 8 * 8 * 8 // 64, dtype=torch.int64)
    words.random_(-(2**63), None, generator=torch.Generator().manual_seed(0))
    keep = np.unpackbits(words.numpy().view(np.uint8), bitorder="little").reshape(2, 8, 8, 8)
    windows = keep.reshape(2, 4, 2, 4, 2, 8).max(axis=(2, 4))  # any kept element per window
    assert np.array_equal(out.detach().permute(0, 2, 3, 1).numpy() > 0, windows.astype(bool))


def test_fused_and_layered_training_agree():
    """Two epochs through the fused blocks and through torch's layers: the same losses."""
    x, y = toy_images(6)
    nets = {}
    for fused in (True, False):
        net = models._new_net(2, 0, (SIZE, SIZE), (0, 1), torch.device("cpu"), fused=fused)
        opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
        xt = torch.from_numpy(x).contiguous(memory_format=torch.channels_last)
        losses = [models._run_epoch(net, opt, xt, None, torch.from_numpy(y), torch.arange(12),
                                    4, torch.device("cpu"))[0] for _ in range(2)]  # fmt: skip
        nets[fused] = losses
    np.testing.assert_allclose(nets[True], nets[False], rtol=1e-4)


def test_fit_cnn_trains_on_its_own_thread_count():
    x, y = toy_images(2)
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        net = tactile.fit_cnn(x, y, epochs=1, batch_size=2, seed=0, device="cpu")
        assert torch.get_num_threads() == 2  # restored
    finally:
        torch.set_num_threads(before)
    assert net.params["n_threads"] == tactile.TRAIN_THREADS == 1
    with pytest.raises(ValueError, match="'n_threads' must be an integer >= 1"):
        tactile.fit_cnn(x, y, epochs=1, seed=0, n_threads=0)


def test_keep_freed_memory_changes_no_number():
    from cracklib._torch import keep_freed_memory

    assert keep_freed_memory() in (True, False)
    assert keep_freed_memory() is keep_freed_memory()  # once per process


def test_stack_images_order():
    img = np.arange(2 * 3 * 2 * 8 * 8, dtype=np.float32).reshape(2, 3, 2, 8, 8)
    out = tactile.stack_images(img)
    assert out.shape == (2, 6, 8, 8)
    np.testing.assert_array_equal(out[1, 3], img[1, 1, 1])  # sensor 1, spectrogram


def test_fit_predict_shapes(tiny_net):
    net, x = tiny_net
    p = net.predict_proba(x)
    assert p.shape == (8,) and p.dtype == np.float64
    assert np.all((p >= 0) & (p <= 1))
    assert set(net.history) == {"loss", "accuracy", "val_loss", "val_accuracy"}
    assert len(net.history["loss"]) == 2 and net.history["val_loss"] == []
    assert net.params["model"] == "cnn" and net.params["n_channels"] == 2


def test_flop_count():
    # 150*150*16*2*9 + 75*75*32*16*9 + 37*37*64*32*9 multiply-accumulates
    assert tactile.conv_macs(2) == 6_480_000 + 25_920_000 + 25_233_408
    # forward and weight gradient of each, input gradient of the second and third only
    assert tactile.train_flops(2) == 6 * tactile.conv_macs(2) - 2 * 6_480_000
    rows = tactile.layer_flops(8)
    assert rows[0]["forward"] == rows[0]["weight_grad"] == 2 * 150 * 150 * 16 * 8 * 9
    assert rows[0]["input_grad"] == 0 and rows[2]["height"] == 37


# ---------------------------------------------------------------------------
# Determinism
# ---------------------------------------------------------------------------
def test_same_seed_same_numbers_and_global_rng_untouched():
    x, y = toy_images(4)
    state = torch.get_rng_state()
    kw = dict(epochs=2, batch_size=4, device="cpu", val=(x, y))
    a = tactile.fit_cnn(x, y, seed=3, **kw)
    b = tactile.fit_cnn(x, y, seed=3, **kw)
    c = tactile.fit_cnn(x, y, seed=4, **kw)
    assert torch.equal(state, torch.get_rng_state())
    np.testing.assert_array_equal(a.predict_proba(x), b.predict_proba(x))
    assert a.history == b.history
    assert not np.array_equal(a.predict_proba(x), c.predict_proba(x))
    assert not torch.are_deterministic_algorithms_enabled()  # restored after training
    tiny = np.nextafter(np.float64(0), np.float64(1))  # a subnormal: flushing ended with training
    assert tiny > 0 and tiny * 2 > tiny


# ---------------------------------------------------------------------------
# The bit dropout
# ---------------------------------------------------------------------------
def drop(x, seed=0):
    return tactile.bit_dropout(x, generator=torch.Generator().manual_seed(seed))


@pytest.mark.parametrize("n", [64, 1000, 100_003])
def test_dropout_zero_fraction_and_scale(n):
    out = drop(torch.full((n,), 3.0))
    n_zero = int((out == 0).sum())
    assert abs(n_zero - n / 2) <= 6 * np.sqrt(n / 4)  # binomial(n, 1/2), 6 sigma
    assert set(out.unique().tolist()) <= {0.0, 6.0}  # kept values scaled by 2


def test_dropout_gradient_matches_mask():
    x = torch.rand(4, 3, 10, 10, requires_grad=True)
    out = drop(x)
    g = torch.rand_like(out)
    out.backward(g)
    kept = out != 0
    torch.testing.assert_close(x.grad, torch.where(kept, 2 * g, 0.0))


@pytest.mark.parametrize("channels_last", [False, True])
def test_dropout_keeps_layout_and_seed(channels_last):
    x = torch.rand(2, 5, 6, 7) + 0.5
    if channels_last:
        x = x.contiguous(memory_format=torch.channels_last)
    out = drop(x, seed=1)
    assert out.stride() == x.stride()
    torch.testing.assert_close(drop(x, seed=1), out, rtol=0, atol=0)
    assert not torch.equal(drop(x, seed=2), out)
    torch.testing.assert_close(out[out != 0], 2 * x[out != 0])


def test_dropout_non_dense_input():
    x = torch.rand(8, 9)[:, ::2] + 0.5  # strided view
    out = drop(x)
    assert out.shape == x.shape and set((out / x).unique().round().tolist()) <= {0.0, 2.0}


def test_dropout_eval_is_identity():
    mod = tactile.torch_modules().BitDropout(torch.Generator()).eval()
    x = torch.rand(3, 4)
    assert mod(x) is x
    assert tactile.bit_dropout(x, generator=torch.Generator(), training=False) is x


def test_dropout_is_element_wise():
    """Masks of different elements are uncorrelated, at every bit lag within a word."""
    n = 2**20
    kept = (drop(torch.ones(n)) != 0).double()
    z = (kept - 0.5) * 2
    bound = 6 / np.sqrt(n)  # 6 sigma of a correlation of n independent +-1 pairs
    for lag in (1, 2, 7, 8, 9, 31, 32, 63, 64, 65, 150):
        corr = float((z[:-lag] * z[lag:]).mean())
        assert abs(corr) < bound, lag
    # each of the 64 bit positions of a random word is fair
    per_bit = kept.reshape(-1, 64).mean(0)
    assert torch.all((per_bit - 0.5).abs() < 6 * 0.5 / np.sqrt(n / 64))


def test_dropout_matches_torch_dropout_in_expectation():
    x = torch.rand(64, 64)
    mean = torch.stack([drop(x, seed=s) for s in range(200)]).mean(0)
    assert float((mean - x).abs().mean()) < 0.06


# ---------------------------------------------------------------------------
# M-CNN, learning, cache
# ---------------------------------------------------------------------------
def test_mcnn_uses_the_features():
    net = (
        tactile.torch_modules()
        .CrackCNN(2, n_features=4, image_shape=(SIZE, SIZE), generator=torch.Generator())
        .eval()
    )
    x = torch.rand(3, 2, SIZE, SIZE)
    a = net(x, torch.zeros(3, 4))
    b = net(x, torch.ones(3, 4))
    assert not torch.allclose(a, b)


def test_mcnn_fit_standardises_features_from_training_only():
    x, y = toy_images(3)
    feats = np.random.default_rng(0).normal(5.0, 2.0, size=(6, 4))
    net = tactile.fit_cnn(x, y, features=feats, epochs=1, batch_size=3, seed=0, device="cpu")
    np.testing.assert_allclose(net.feature_mean, feats.mean(0))
    assert net.params["model"] == "mcnn" and net.params["n_features"] == 4
    p1 = net.predict_proba(x, feats)
    p2 = net.predict_proba(x, feats + 100.0)
    assert not np.allclose(p1, p2)
    with pytest.raises(ValueError, match="needs 'features'"):
        net.predict_proba(x)


def test_tiny_cnn_learns_a_separable_task():
    x, y = toy_images(12)
    # Keras' batch-norm momentum (0.99) needs a few hundred steps before the running
    # statistics used in evaluation mode settle: 40 epochs of 12 steps.
    net = tactile.fit_cnn(x, y, epochs=40, batch_size=2, seed=0, device="cpu")
    xt, yt = toy_images(6, seed=1)
    m = metrics.classification_metrics(yt, net.predict_proba(xt))
    assert m["accuracy"] == 100.0
    assert net.history["loss"][-1] < net.history["loss"][0]


def test_cached_fit_reloads_cnn(tmp_path, tiny_net):
    net, x = tiny_net
    key = cache.model_params("cnn_P", train_ids=[f"a{i}" for i in range(8)], epochs=2)
    calls = []

    def fit():
        calls.append(1)
        return net

    first = cache.cached_fit(key, fit, folder=tmp_path)
    again = cache.cached_fit(key, fit, folder=tmp_path)
    assert len(calls) == 1 and first is net
    assert isinstance(again, tactile.TrainedNet) and again is not net
    np.testing.assert_array_equal(again.predict_proba(x), net.predict_proba(x))
    assert again.history == net.history and again.params == net.params
    assert [p.suffix for p in tmp_path.iterdir()] == [".pt"]
    other = cache.model_params("cnn_P", train_ids=[f"a{i}" for i in range(8)], epochs=3)
    cache.cached_fit(other, fit, folder=tmp_path)
    assert len(calls) == 2


def test_cached_fit_reloads_rf_and_checks_type(tmp_path):
    X = np.r_[np.zeros((5, 2)), np.ones((5, 2))]
    y = [0] * 5 + [1] * 5
    key = cache.model_params("rf_P", train_ids=list("abcdefghij"), seed=0)
    rf = cache.cached_fit(key, lambda: tactile.fit_rf(X, y, seed=0), folder=tmp_path)
    back = cache.cached_fit(key, lambda: 1 / 0, folder=tmp_path)
    np.testing.assert_array_equal(back.predict_proba(X), rf.predict_proba(X))
    with pytest.raises(TypeError, match="must return a TrainedNet or a TrainedRF"):
        cache.cached_fit(cache.model_params("x", train_ids=[]), lambda: 3, folder=tmp_path)


# ---------------------------------------------------------------------------
# Random Forest and input checks
# ---------------------------------------------------------------------------
def test_rf_deterministic_and_table_columns():
    rng = np.random.default_rng(0)
    table = pd.DataFrame(rng.normal(size=(30, 3)), columns=["a", "b", "c"])
    table["label"] = np.where(table["a"] > 0, "crack", "no_crack")
    a = tactile.fit_rf(table, table["label"], seed=1)
    b = tactile.fit_rf(table, table["label"], seed=1)
    np.testing.assert_array_equal(a.predict_proba(table), b.predict_proba(table))
    shuffled = table[["c", "label", "b", "a"]]  # reordered to the training columns
    np.testing.assert_array_equal(a.predict_proba(shuffled), a.predict_proba(table))
    assert a.model.n_estimators == 100
    with pytest.raises(ValueError, match="lacks the training column"):
        a.predict_proba(table[["a", "b"]])


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"epochs": 0}, ValueError, "'epochs' must be an integer >= 1"),
        ({"batch_size": 2.5}, ValueError, "'batch_size' must be an integer"),
        ({"lr": -1.0}, ValueError, "'lr' must be a finite number > 0"),
        ({"seed": None}, TypeError, "'seed' must be a non-negative int"),
        ({"val": ([1],)}, ValueError, "'val' must be None or"),
    ],
)
def test_fit_cnn_rejects_bad_options(kwargs, error, match):
    x, y = toy_images(2)
    kw = {"seed": 0, "epochs": 1} | kwargs
    with pytest.raises(error, match=match):
        tactile.fit_cnn(x, y, **kw)


def test_fit_cnn_rejects_bad_data():
    x, y = toy_images(2)
    with pytest.raises(ValueError, match="one label per image"):
        tactile.fit_cnn(x, y[:3], seed=0)
    with pytest.raises(ValueError, match=r"must be \(N, C, H, W\)"):
        tactile.fit_cnn(x[:, 0], y, seed=0)
    with pytest.raises(ValueError, match="Invalid value for the 'labels' parameter"):
        tactile.encode_labels(["crack", "maybe"])


# ---------------------------------------------------------------------------
# Scores
# ---------------------------------------------------------------------------
def test_metrics_hand_case():
    # tp=2, fp=1, fn=1, tn=2
    m = metrics.classification_metrics([1, 1, 1, 0, 0, 0], [0.9, 0.6, 0.4, 0.7, 0.2, 0.1])
    assert m == pytest.approx(
        {"accuracy": 400 / 6, "precision": 200 / 3, "recall": 200 / 3, "f1": 200 / 3}
    )
    assert tuple(m) == metrics.METRICS


def test_metrics_all_negative_predictions_no_warning():
    m = metrics.classification_metrics(["crack", "no_crack", "no_crack"], [0.1, 0.2, 0.3])
    assert m == pytest.approx({"accuracy": 200 / 3, "precision": 0.0, "recall": 0.0, "f1": 0.0})


def test_metrics_threshold_and_errors():
    assert metrics.classification_metrics([1, 0], [0.3, 0.1], threshold=0.3)["recall"] == 100.0
    with pytest.raises(ValueError, match=r"must have shape \(2,\)"):
        metrics.classification_metrics([1, 0], [0.3])
    with pytest.raises(ValueError, match=r"probabilities in \[0, 1\]"):
        metrics.classification_metrics([1, 0], [1.3, 0.0])


def _count_metrics(y, pred):
    """The former hand-written scores (counts): the reference of :func:`metrics._metrics`."""
    tp = int(np.sum(pred & (y == 1)))
    fp = int(np.sum(pred & (y == 0)))
    fn = int(np.sum(~pred & (y == 1)))
    undefined = float("nan")
    no_crack = tp + fn == 0
    precision = tp / (tp + fp) if tp + fp else (undefined if no_crack else 0.0)
    recall = undefined if no_crack else tp / (tp + fn)
    if tp + fp + fn == 0:
        f1 = undefined
    else:
        f1 = 2 * precision * recall / (precision + recall) if tp else 0.0
    accuracy = float(np.mean(pred == (y == 1)))
    return {
        "accuracy": 100.0 * accuracy,
        "precision": 100.0 * precision,
        "recall": 100.0 * recall,
        "f1": 100.0 * f1,
    }


def _same(a: dict, b: dict) -> bool:
    """Equal keys, python floats, bit-identical values (NaN equal to NaN)."""
    return list(a) == list(b) and all(
        type(a[k]) is float and type(b[k]) is float and np.array_equal(a[k], b[k], equal_nan=True)
        for k in a
    )


def test_metrics_match_the_count_reference_bit_for_bit():
    rng = np.random.default_rng(0)
    cases = [(np.zeros(n, np.int64), np.zeros(n, bool)) for n in (1, 5)]
    cases += [(np.ones(n, np.int64), np.ones(n, bool)) for n in (1, 5)]
    cases += [(np.zeros(4, np.int64), np.ones(4, bool)), (np.ones(4, np.int64), np.zeros(4, bool))]
    for _ in range(250):  # scikit-learn takes milliseconds a call
        n = int(rng.integers(1, 120))
        y = (rng.random(n) < rng.random()).astype(np.int64)
        cases.append((y, rng.random(n) < rng.random()))
    for i, (y, pred) in enumerate(cases):
        new, ref = metrics._metrics(y, pred), _count_metrics(y, pred)
        assert _same(new, ref), (y, pred, new, ref)
        if i % 10:
            continue
        proba = pred.astype(float)
        assert _same(metrics.classification_metrics(y, proba), ref)
        assert _same(
            metrics.classification_metrics(np.where(y == 1, "crack", "no_crack"), proba), ref
        )


def test_metrics_f1_is_sklearns_up_to_rounding():
    from sklearn.metrics import f1_score

    rng = np.random.default_rng(1)
    for _ in range(60):
        n = int(rng.integers(1, 60))
        y, pred = (rng.random(n) < 0.5).astype(np.int64), rng.random(n) < 0.5
        ref = 100.0 * f1_score(y, pred.astype(np.int64), zero_division=np.nan)
        assert np.allclose(
            metrics._metrics(y, pred)["f1"], ref, rtol=1e-14, atol=0, equal_nan=True
        )


def test_metrics_empty_labels_refused():
    with pytest.raises(ValueError, match="'y_true' is empty"):
        metrics.classification_metrics([], [])


def test_recall_first_threshold_hand_case():
    y = [1, 1, 1, 1, 1, 0, 0, 0]
    p = [0.95, 0.9, 0.7, 0.3, 0.2, 0.6, 0.25, 0.1]
    assert metrics.recall_first_threshold(y, p, min_recall=0.6) == 0.7  # 3 of 5
    assert metrics.recall_first_threshold(y, p, min_recall=0.8) == 0.3  # 4 of 5
    t = metrics.recall_first_threshold(y, p, min_recall=0.95)  # all 5
    assert t == 0.2 and metrics.classification_metrics(y, p, threshold=t)["recall"] == 100.0
    with pytest.raises(ValueError, match="'min_recall' must be a fraction"):
        metrics.recall_first_threshold(y, p, min_recall=1.5)


@settings(max_examples=40, deadline=None)
@given(
    n0=st.integers(1, 40),
    n1=st.integers(1, 40),
    seed=st.integers(0, 2**16),
    fractions=st.sampled_from([(0.6, 0.2, 0.2), (0.8, 0.2, 0.0), (0.5, 0.25, 0.25)]),
)
def test_split_is_stratified_and_disjoint(n0, n1, seed, fractions):
    y = np.r_[np.zeros(n0, int), np.ones(n1, int)]
    parts = evaluate.split_indices(y, fractions=fractions, seed=seed)
    joined = np.concatenate(parts)
    assert np.array_equal(np.sort(joined), np.arange(y.size))  # disjoint, complete
    for part, f in zip(parts, fractions, strict=True):
        for cls, n in ((0, n0), (1, n1)):
            assert abs(np.sum(y[part] == cls) - f * n) < 1.0  # per-class share
    again = evaluate.split_indices(y, fractions=fractions, seed=seed)
    assert all(np.array_equal(a, b) for a, b in zip(parts, again, strict=True))


def test_split_rejects_bad_fractions():
    with pytest.raises(ValueError, match="'fractions' must be 3 non-negative shares"):
        evaluate.split_indices([0, 1], fractions=(0.5, 0.2, 0.2), seed=0)


def test_mean_std():
    rows = [{"f1": 80.0, "recall": 90.0}, {"f1": 90.0, "recall": 100.0}]
    s = evaluate.mean_std(rows)
    assert s["f1"] == {"mean": 85.0, "std": 5.0, "n": 2}
    assert evaluate.mean_std(rows, keys=["recall"], ddof=1)["recall"]["std"] == pytest.approx(
        np.sqrt(50)
    )
    assert evaluate.format_mean_std(s["recall"], digits=1) == "95.0 ± 5.0"
    with pytest.raises(ValueError, match="at least one row"):
        evaluate.mean_std([])
