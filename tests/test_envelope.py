"""The envelope: a small seeded random draw over the five seed motorcycles, run and classified;
the classification itself on made-up outcomes."""

import math

import numpy as np
import pytest

from cornering.harness import envelope as env
from cornering.harness.validate import Outcome


@pytest.fixture(scope="module")
def small_envelope():
    """Four solver-held turns per seed motorcycle (seed 7), settled and compared at dt only."""
    turns = env.draw_turns(env.SEED_BIKES, n=4, seed=7)
    return turns, env.run_envelope(turns, extrapolate_dt=False, jobs=2, stability=None)


def test_the_draw_is_seeded_held_and_both_directions():
    a = env.draw_turns(("venox",), n=2, seed=3)
    b = env.draw_turns(("choinori", "venox"), n=2, seed=3)
    assert [t.scenario for t in a] == [t.scenario for t in b if t.scenario.bike == "venox250"]
    assert [t.scenario.radius for t in a] != [t.scenario.radius for t in
                                              env.draw_turns(("venox",), n=2, seed=4)]
    for t in a:
        lo, hi = env.RADIUS_RANGE_M
        assert lo <= t.scenario.radius <= hi
        assert math.radians(env.ROLL_RANGE_DEG[0]) <= t.roll <= math.radians(env.ROLL_RANGE_DEG[1])
    with pytest.raises(ValueError, match="whole number"):
        env.draw_turns(("venox",), n=0)


def test_a_small_envelope_passes_inside_the_tyre_data(small_envelope):
    turns, outcomes = small_envelope
    assert len(outcomes) == 20
    assert {o.turn.scenario.turn for o in outcomes} == {"left", "right"}
    for o in outcomes:
        assert o.klass in env.CLASSES
        if not o.turn.in_data:
            # refused up front: never simulated, never counted
            assert o.klass == "outside tyre data" and o.outcome is None
            assert "beyond lambda_max" in o.detail
        elif o.klass == "pass":
            assert o.outcome.run.settled and o.outcome.passed
        else:
            # a failure names its class and why
            assert o.klass in ("controller", "unstable", "mismatch") and o.detail
    rates = env.pass_rates(outcomes)
    # measured: all but one in-data turn pass; the Grand King at R = 9.4 m, 41 deg of roll,
    # 8.8 m/s capsizes (class controller): issue 20's 99 % is not reached at tight radii
    assert rates["all"]["pass"] >= rates["all"]["in_data"] - 1
    assert rates["all"]["in_data"] == sum(t.in_data for t in turns)
    rows = [env.envelope_row(o) for o in outcomes]
    cols = set(env.envelope_columns())
    assert all(set(r) <= cols and set(env.ENVELOPE_COLUMNS) <= set(r) for r in rows)
    assert sum(r["envelope_class"] == "pass" for r in rows) == rates["all"]["pass"]
    lines = env.summary_text(outcomes)
    assert lines[0].startswith("motorcycle1: ") and "in-data turns pass" in lines[0]


def test_the_envelope_report_and_map(small_envelope, tmp_path):
    import matplotlib.pyplot as plt
    _, outcomes = small_envelope
    venox = [o for o in outcomes if o.turn.scenario.bike == "venox250"]
    paths = env.write_envelope_report(venox, tmp_path / "rep", total_wall=1.0)
    names = {p.name for p in paths}
    assert {"envelope.md", "summary.md", "report.html", "envelope_venox250.png"} <= names
    text = (tmp_path / "rep" / "envelope.md").read_text()
    assert "venox250: " in text and "in-data turns pass" in text
    assert "Every failure" in (tmp_path / "rep" / "report.html").read_text() or all(
        o.klass in ("pass", "outside tyre data") for o in venox)
    fig = env.map_figure("venox250", outcomes, n=30)
    try:
        ax = fig.axes[0]
        drawn = sum(len(line.get_xdata()) for line in ax.lines if line.get_zorder() == 6)
        assert drawn == sum(o.turn.scenario.bike == "venox250" for o in outcomes)
        assert "in-data random turns pass" in ax.get_title()
    finally:
        plt.close(fig)


def _turn(in_data=True):
    sc = env.draw_turns(("venox",), n=1, seed=1)[0].scenario
    lim = math.radians(5.0)
    return env.EnvelopeTurn(sc, 0.3, 15.0, 0.01, 0.02 if in_data else 0.1, (lim, lim))


class _Run:
    def __init__(self, settled, reason="settled", detail=""):
        self.settled, self.reason, self.detail = settled, reason, detail


def test_classes_of_failures():
    t = _turn()
    unsettled = Outcome(t.scenario, run=_Run(False, "time limit", "not settled after 60 s"))
    assert env.classify(t, unsettled)[0] == "controller"
    growing = dict(quantity="steer", growth=5.0, frequency=2.4)
    klass, detail = env.classify(t, unsettled, evidence=growing)
    assert klass == "unstable" and "2.40 Hz" in detail
    # slow growth is the rider's loops, not the bike's modes
    assert env.classify(t, unsettled, evidence=dict(growing, frequency=0.2))[0] == "controller"
    # a pluggable stability classifier (the dynamic model's modes once installed)
    unsettled.analytic = object()
    klass, detail = env.classify(t, unsettled, stability=lambda b, s: (True, "weave grows"))
    assert klass == "unstable" and detail.startswith("weave grows")
    assert env.classify(t, unsettled, stability=lambda b, s: (False, "stable"))[0] == "controller"
    refused = env.envelope_outcome(_turn(in_data=False))
    assert refused.klass == "outside tyre data" and refused.outcome is None


def test_growth_evidence_of_a_history():
    t = np.arange(0.0, 10.0, 0.01)
    grow = {"t": t, "roll": 0.5 + 1e-3 * np.exp(0.6 * t) * np.sin(2 * np.pi * 2.0 * t),
            "steer": np.full(t.size, 0.01)}
    ev = env.oscillation_evidence(grow)
    assert ev["quantity"] == "roll" and ev["growth"] > env.GROWTH_FACTOR
    assert ev["frequency"] == pytest.approx(2.0, rel=0.05)
    steady = dict(grow, roll=0.5 + 1e-3 * np.sin(2 * np.pi * 2.0 * t))
    assert env.oscillation_evidence(steady)["growth"] == pytest.approx(1.0, rel=0.1)
    assert env.oscillation_evidence({"t": t[:100], "roll": t[:100], "steer": t[:100]}) == {}


def test_a_scenario_outside_the_tyre_data_is_refused_not_run():
    from cornering.harness.scenario import load_scenarios
    from cornering.harness.validate import run_scenario
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "outside.yaml"
        f.write_text("schema: cornering-scenarios/1\nscenarios:\n"
                     "  - {name: gtr-outside, bike: yamaha, radius_m: 57.048, roll_deg: 44.9}\n")
        (sc,) = load_scenarios(f)
    out = run_scenario(sc)
    assert out.run is None and not out.passed
    assert out.error.startswith("outside tyre data: rear slip") and "lambda_max" in out.error


def test_cli_envelope_refuses_what_it_would_not_apply():
    import subprocess
    import sys
    from pathlib import Path
    exe = Path(sys.executable).with_name("cornering")
    for argv, text in ((["--bank", "5"], "do not apply"),):
        p = subprocess.run([str(exe), "validate", "--envelope", "2", *argv], capture_output=True,
                           text=True, cwd=Path(__file__).parents[1])
        assert p.returncode == 2 and text in p.stderr and "Traceback" not in p.stderr


def test_cli_envelope_interrupted_keeps_the_finished_turns(small_envelope, tmp_path, monkeypatch,
                                                          capsys):
    """Ctrl-C part-way: one line, exit 130, and the turns that finished are in the CSV."""
    import csv

    from cornering import cli
    from cornering.common.errors import SweepInterrupted
    turns, outcomes = small_envelope
    done = [o if i % 2 == 0 else None for i, o in enumerate(outcomes)]

    def interrupted(*args, **kwargs):
        raise SweepInterrupted(f"interrupted: {sum(o is not None for o in done)} of "
                               f"{len(done)} turns had finished", done)
    monkeypatch.setattr(env, "run_envelope", interrupted)
    monkeypatch.setattr(env, "draw_turns", lambda *a, **k: turns)
    out = tmp_path / "env.csv"
    rc = cli.main(["validate", "--envelope", "4", "--quiet", "--csv", str(out),
                   "--report", str(tmp_path / "rep")])
    err = capsys.readouterr().err
    assert rc == cli.EXIT_INTERRUPTED and "Traceback" not in err
    assert "finished turns are in" in err
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == sum(o is not None for o in done)
    assert not (tmp_path / "rep").exists()          # no report of a partial sweep
