"""Measured bicycles (issue 19): BicycleParameters files, their linear theory, and what each path
does with a measured tensor that breaks the triangle inequality."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import cornering as cg
from cornering.bike import benchmark as published
from cornering.bike.bicycleparameters import (canonical_matrices, critical_speeds,
                                              linear_steady_ratios, principal_uncertainty,
                                              read_benchmark_file)
from cornering.bike.params import known_bikes, load_bike, physical
from cornering.bike.steady import solve_turn
from cornering.common.massprops import inertia_problem
from cornering.common.schema import ModelError

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "models" / "measured" / "bicycleparameters"
MEASURED = [k for k in known_bikes() if k.startswith("bp_")]
# Meijaard et al. 2007, table/eq. values (docs/references.md)
M = np.array([[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]])
C1 = np.array([[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]])


def test_ten_measured_bicycles_are_registered():
    assert len(MEASURED) == 10
    assert {"bp_browser", "bp_yellow", "bp_yellowrev"} <= set(MEASURED)


def test_canonical_matrices_reproduce_the_published_benchmark():
    p, _ = read_benchmark_file(DATA / "BenchmarkBenchmark.txt")
    m, c1, k0, k2 = canonical_matrices(p)
    for ours, theirs in ((m, M), (c1, C1), (k0, published.K0), (k2, published.K2)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-13)
    cs = critical_speeds(p)
    assert cs["weave"] == pytest.approx(published.WEAVE_SPEED, rel=1e-10)
    assert cs["capsize"] == pytest.approx(published.CAPSIZE_SPEED, rel=1e-10)


def test_bad_benchmark_files_name_the_line(tmp_path):
    good = (DATA / "BrowserBenchmark.txt").read_text()
    for text, words in ((good + "IBxx = 1.0+/-0.1\n", "given twice"),
                        (good + "foo = 1\n", "foo: line 27: unknown benchmark parameter"),
                        (good.replace("mB = 9.86", "mB = nine"), "is not a number"),
                        ("\n".join(good.splitlines()[1:]), "IBxx: missing")):
        f = tmp_path / "x.txt"
        f.write_text(text)
        with pytest.raises(ModelError, match=words):
            read_benchmark_file(f)


@pytest.mark.parametrize("key", MEASURED + ["benchmark_bicycle"])
def test_measured_bicycle_against_its_linear_theory(key):
    """At R = 5 km the solver's steady turn is the linear theory's to the nonlinear remainder
    (order δ ~ w/R ~ 2e-4 of the leading terms, squared); measured: roll/steer within 2.3e-6,
    torque/steer within 9.3e-8 of its scale, the zero-torque speed within 4.3e-7."""
    bike = load_bike(key)
    p = bike.benchmark_parameters
    _, _, k0, k2 = canonical_matrices(p)
    for v in (1.0, 3.0, 5.0, 8.0):
        res = solve_turn(bike, 5000.0, v, find_limit=False)
        assert res.ok, res.message()
        rs, ts = linear_steady_ratios(p, v)
        K = p["g"] * k0 + v * v * k2
        assert res.roll / res.steer == pytest.approx(rs, rel=1e-5)
        scale = abs(K[1, 1]) + abs(K[1, 0] * rs)
        assert abs(res.steer_torque / res.steer - ts) < 1e-6 * scale
    capsize = critical_speeds(p)["capsize"]
    if capsize is not None:
        zero = brentq(lambda v: solve_turn(bike, 5000.0, v, find_limit=False).steer_torque,
                      0.8 * capsize, 1.2 * capsize, xtol=1e-12)
        assert zero == pytest.approx(capsize, rel=2e-6)


def test_a_tensor_outside_the_triangle_is_solved_as_measured_and_simulated_corrected():
    bike = load_bike("browser")
    p = bike.benchmark_parameters
    # the solver's rear frame is the file's tensor in our axes (I_xz changes sign)
    expected = np.array([[p["IBxx"], 0.0, -p["IBxz"]], [0.0, p["IByy"], 0.0],
                         [-p["IBxz"], 0.0, p["IBzz"]]])
    np.testing.assert_allclose(bike.rear_frame.inertia, expected, rtol=0, atol=1e-12)
    assert inertia_problem(bike.rear_frame.inertia) is not None
    assert [c.link for c in bike.sim_corrections] == ["rear_frame"]
    note = next(n for n in bike.notes if "sigma" in n)
    assert "5.2 sigma" in note and "outside the stated uncertainty" in note
    built = physical(bike)
    assert all(inertia_problem(b.inertia) is None for b in built.links().values())
    assert built.rear_frame.mass == bike.rear_frame.mass
    yellow = load_bike("yellow")
    assert "within the stated uncertainty" in next(n for n in yellow.notes if "sigma" in n)


def test_principal_uncertainty_is_first_order_exact():
    inertia = np.array([[0.53, 0.0, 0.116], [0.0, 1.316, 0.0], [0.116, 0.0, 0.757]])
    sigma = np.array([[0.0025, 0.0, 0.0011], [0.0, 0.004, 0.0], [0.0011, 0.0, 0.0033]])
    d, s = principal_uncertainty(inertia, sigma)
    rng = np.random.default_rng(1)
    draws = []
    for _ in range(4000):
        e = rng.normal(size=(3, 3)) * sigma
        e = np.triu(e) + np.triu(e, 1).T
        w = np.linalg.eigvalsh(inertia + e)
        draws.append(w[2] - w[0] - w[1])
    assert np.mean(draws) == pytest.approx(d, abs=3 * s / math.sqrt(4000) + 1e-4)
    assert np.std(draws) == pytest.approx(s, rel=0.08)


def test_txt_and_imported_yaml_are_the_same_bike(tmp_path):
    txt = DATA / "BrowserBenchmark.txt"
    out = tmp_path / "browser.yaml"
    assert cg.api.import_bicycle(txt, out) == out
    a, b = load_bike(txt), load_bike(out)
    for attr in ("front", "rear"):
        np.testing.assert_array_equal(getattr(a, attr).inertia, getattr(b, attr).inertia)
    assert a.benchmark_parameters == b.benchmark_parameters
    assert a.uncertainties == b.uncertainties
    text = cg.api.describe_bike(b)
    assert "simulation only" in text and "IBxx" not in text and "Ixx ±0.00248" in text


def test_cli_reads_a_bicycleparameters_file():
    exe = Path(sys.executable).with_name("cornering")
    proc = subprocess.run([str(exe), "solve", "--model-file",
                           str(DATA / "YellowBenchmark.txt"), "--radius", "30", "--speed", "5",
                           "--json"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert '"converged": true' in proc.stdout


def _canonical_eigenvalues(p: dict, v: float) -> np.ndarray:
    """Roots of det(M s² + v C1 s + g K0 + v² K2) = 0, the linear theory's four."""
    m, c1, k0, k2 = canonical_matrices(p)
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(m, p["g"] * k0 + v * v * k2), -np.linalg.solve(m, v * c1)]])
    return np.linalg.eigvals(a)


@pytest.mark.parametrize("key", MEASURED)
def test_measured_bicycle_straight_running_modes(key):
    """Upright straight running on ideal tyres: the dynamic model's roll-and-steer eigenvalues
    are the canonical matrices' at 0.5-10 m/s (measured: within 1.4e-12 relative over the ten;
    1e-9 asserted), its weave changes sign at the linear theory's weave speed, and the modes'
    names hold at 5 m/s."""
    from cornering.bike import modes as md
    from cornering.bike.dynamics import DynamicModel, Road
    bike = load_bike(key)
    p = bike.benchmark_parameters
    model = DynamicModel.from_bike(bike)
    speeds = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0])
    worst = 0.0
    for v, op in zip(speeds, md.straight_running_batch(model, speeds)):
        a, *_ = md.linearise(model, op.z[None], op.u[None], math.inf, 1.0, Road(), op.pitch,
                             path=False)
        ev = np.linalg.eigvals(a[0])
        zero = np.argmin(np.abs(ev))
        assert abs(ev[zero]) < 1e-10                       # the speed mode
        ev = np.delete(ev, zero)
        for r in _canonical_eigenvalues(p, v):
            got = ev[np.argmin(np.abs(ev - r))]
            worst = max(worst, abs(got - r) / max(abs(r), 1e-3))
    assert worst < 1e-9
    weave = critical_speeds(p)["weave"]
    below = md.stability(bike, math.inf, weave * (1 - 1e-6)).mode("weave").real
    above = md.stability(bike, math.inf, weave * (1 + 1e-6)).mode("weave").real
    assert below > 0 > above
    ref = _canonical_eigenvalues(p, 5.0)
    named = md.stability(bike, math.inf, 5.0).mode("weave").eigenvalue
    assert min(abs(named - r) for r in ref) < 1e-9 * abs(named)
    assert abs(named.imag) > 0
