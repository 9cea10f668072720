"""soda_rs.Gng against `soda gng fit`: the same CSV gives the same model bytes."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import soda_rs


def cli_fit(soda_bin, csv, out, *flags):
    subprocess.run([str(soda_bin), "gng", "fit", "--input", str(csv), "--out", str(out), *flags], check=True, capture_output=True)
    return out.read_bytes()


@pytest.mark.parametrize(
    "preset, overrides, flags",
    [
        ("fritzke", {}, []),
        ("fritzke", {"max_units": 30, "lambda": 50}, ["--set", "max_units=30", "--set", "lambda=50"]),
        ("soda-laser", {"max_units": 12}, ["--gng-preset", "soda-laser", "--set", "max_units=12"]),
    ],
)
def test_same_csv_same_bytes_as_the_cli(soda_bin, tmp_path, preset, overrides, flags):
    x = np.random.default_rng(1).random((3000, 3), dtype=np.float32)
    csv = tmp_path / "x.csv"
    np.savetxt(csv, x, delimiter=",", fmt="%s")
    want = cli_fit(soda_bin, csv, tmp_path / "cli.gng", *flags)
    ours = soda_rs.Gng(preset, **overrides).fit(soda_rs.Gng.read_csv(csv))
    assert ours.to_bytes() == want
    ours.save(tmp_path / "py.gng")
    assert (tmp_path / "py.gng").read_bytes() == want
    # A float32 array holding the same numbers trains the same network.
    assert soda_rs.Gng(preset, **overrides).fit(x).to_bytes() == want


def test_shuffled_epochs_match_the_cli(soda_bin, tmp_path):
    x = np.random.default_rng(2).normal(size=(500, 2)).astype(np.float32)
    csv = tmp_path / "x.csv"
    np.savetxt(csv, x, delimiter=",", fmt="%s")
    want = cli_fit(soda_bin, csv, tmp_path / "cli.gng", "--epochs", "3", "--shuffle", "--seed", "7")
    assert soda_rs.Gng().fit(x, epochs=3, shuffle=True, seed=7).to_bytes() == want


def test_load_features_winner_top_n_partial_fit(soda_bin, tmp_path):
    x = np.random.default_rng(3).random((2000, 2), dtype=np.float32)
    g = soda_rs.Gng(max_units=25).fit(x)
    g.save(tmp_path / "m.gng")
    h = soda_rs.Gng.load(tmp_path / "m.gng")
    assert h.to_bytes() == g.to_bytes() and h.units == g.units > 10 and h.dim == 2
    f = h.features(x[:50])
    assert f.shape == (50, g.units) and f.dtype == np.float32 and ((f >= 0) & (f <= 1)).all()
    d = ((x[:50, None, :] - h.prototypes[None]) ** 2).sum(-1)
    np.testing.assert_array_equal(h.winner(x[:50]), d.argmin(1))
    np.testing.assert_array_equal(h.top_n(x[:50], 3)[:, 0], d.argmin(1))
    np.testing.assert_array_equal(h.top_n(x[:50], 4), np.argsort(d, axis=1, kind="stable")[:, :4])
    # partial_fit in two halves is one fit over the whole, in order.
    p = soda_rs.Gng(max_units=25).partial_fit(x[:1000]).partial_fit(x[1000:])
    assert p.to_bytes() == g.to_bytes()
    out = subprocess.run([str(soda_bin), "gng", "show", str(tmp_path / "m.gng")], check=True, capture_output=True, text=True)
    assert str(g.units) in out.stdout


def test_errors_are_the_clis(soda_bin, tmp_path):
    with pytest.raises(soda_rs.SodaError) as e:
        soda_rs.Gng(bogus=1)
    cli = subprocess.run([str(soda_bin), "gng", "fit", "--input", "x", "--out", "y", "--set", "bogus=1"], capture_output=True, text=True)
    assert cli.returncode == 1 and cli.stderr.strip() == f"error: {e.value}"
    with pytest.raises(soda_rs.SodaError, match="no network yet"):
        soda_rs.Gng().winner(np.zeros((1, 2), dtype=np.float32))
    g = soda_rs.Gng(max_units=5).fit(np.random.default_rng(0).random((100, 2)))
    with pytest.raises(soda_rs.SodaError, match="3 columns for a network of dimension 2"):
        g.features(np.zeros((1, 3)))
    with pytest.raises(soda_rs.SodaError, match="missing.gng"):
        soda_rs.Gng.load(tmp_path / "missing.gng")
