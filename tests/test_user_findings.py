"""What a new user and a hostile tester found (issue 16): one test per finding, each able to fail.

The item numbers are the issue's.
"""

import csv
import json
import math
import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import cornering as cg
from cornering.bike.params import load_bike
from cornering.cli import main
from cornering.common.files import OutputError, Outputs, write_text
from cornering.common.schema import ModelError, read_yaml

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
VENOX = ROOT / "models" / "bikes" / "venox250.yaml"


def run(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:       # argparse's own errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def cli(*argv, **kw):
    return subprocess.run([str(BIN / "cornering"), *map(str, argv)], capture_output=True,
                          text=True, **kw)


# ---- 1. a silent wrong "settled" -----------------------------------------------------------

def test_1_upright_start_settles_on_a_measured_circle_or_not_at_all():
    bike = load_bike("venox")
    run_ = cg.simulate(bike, 15.0, 10.0, init="upright", duration=60.0)
    d = run_.diagnostics
    assert run_.settled, run_.detail
    assert d["capture_time"] is not None
    assert run_.settle_time >= d["capture_time"] + run_.config.settle_window
    s = run_.state
    # the measured radius, and the path's own curvature, are the circle asked for
    assert s["radius"] == pytest.approx(15.0, abs=0.02)
    assert s["speed"] / s["yaw_rate"] == pytest.approx(15.0, rel=2e-3)


def test_1_no_settle_check_before_the_circle_is_taken():
    bike = load_bike("venox")
    short = cg.simulate(bike, 15.0, 10.0, init="upright", duration=5.0)
    assert not short.settled
    h = short.history
    # before capture the recorded radius is the path's own (V / yaw rate), never the target
    before = h["t"] < (short.diagnostics["capture_time"] or math.inf)
    radii = h["radius"][before][10:]
    assert radii.size and not (abs(radii - 15.0) < 1e-9).any()


# ---- 2. ranges and digits -----------------------------------------------------------------

@pytest.mark.parametrize("kw", [dict(radius=1e170, speed=20), dict(radius=0.5, speed=5),
                                dict(radius=50, speed=500), dict(radius=50, speed=1e-3)])
def test_2_solver_refuses_out_of_range_turns(kw):
    with pytest.raises(ValueError, match="must be between"):
        cg.solve(load_bike("venox"), kw["radius"], speed=kw["speed"])


def test_2_simulation_refuses_radius_beyond_its_range():
    with pytest.raises(ValueError, match="for the simulation"):
        cg.simulate(load_bike("venox"), 1e6, 20.0)


def test_2_small_values_never_print_as_zero():
    from cornering.api import _f
    assert _f(2.0e-4) not in ("0.0000", "0")
    assert float(_f(2.0e-4)) == pytest.approx(2.0e-4)
    assert _f(-1.9e-5, sign=True).startswith("-") and float(_f(-1.9e-5, sign=True)) != 0


# ---- 3. typos and impossible values in model and scenario files ---------------------------

def _edited(tmp_path, old, new, name="bike.yaml"):
    text = VENOX.read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new))
    return p


def test_3_unknown_key_in_a_model_file_is_named(tmp_path):
    p = _edited(tmp_path, "xz: -1.7799", "x_z: -1.7799")
    with pytest.raises(ModelError, match=r"rear_assembly\.inertia_kgm2\.x_z: unknown key"):
        load_bike(p)
    p = _edited(tmp_path, "schema: cornering-bike/1", "schema: cornering-bike/1\ntyre_modle: ideal")
    with pytest.raises(ModelError, match="tyre_modle: unknown key"):
        load_bike(p)


def test_3_duplicate_key_is_named(tmp_path):
    p = _edited(tmp_path, "  caster_deg: 34", "  caster_deg: 34\n  caster_deg: 30")
    with pytest.raises(ModelError, match=r"caster_deg: duplicate key"):
        load_bike(p)


def test_3_negative_caster_and_rider_below_the_road_are_refused(tmp_path):
    p = _edited(tmp_path, "caster_deg: 34", "caster_deg: -34")
    with pytest.raises(ModelError, match="caster_deg: must be at least 0"):
        load_bike(p)
    from cornering.bike.variants import Posture
    with pytest.raises(ValueError, match="rider height shift"):
        cg.solve("venox", 50, speed=20, posture=Posture(up=-5))


def test_3_scenario_typo_is_a_failed_row_naming_the_key(tmp_path):
    from cornering.harness.scenario import load_scenarios
    f = tmp_path / "s.yaml"
    f.write_text("schema: cornering-scenarios/1\nscenarios:\n"
                 "  - {name: ok, bike: venox, radius_m: 50, speed_mps: 20}\n"
                 "  - {name: typo, bike: venox, radius_m: 50, speed_mps: 20, dt: 0.001}\n"
                 "  - {name: nobike, bike: harley, radius_m: 50, speed_mps: 20}\n")
    ok, typo, nobike = load_scenarios(f)
    assert not ok.error
    assert "scenarios[1].dt: unknown key" in typo.error
    assert "known bikes" in nobike.error
    g = tmp_path / "d.yaml"
    g.write_text("schema: cornering-scenarios/1\nschema: cornering-scenarios/1\nscenarios: []\n")
    with pytest.raises(ModelError, match="duplicate key"):
        load_scenarios(g)


# ---- 4. one roll limit ----------------------------------------------------------------------

def test_4_a_turn_beyond_80_degrees_of_roll_is_not_held():
    res = cg.solve("whipple", 2.0, speed=100.0)
    assert not res.ok
    assert "80 deg" in res.message() and "largest feasible speed" in res.message()


# ---- 5. cg.validate stays the function -------------------------------------------------------

def test_5_importing_every_module_leaves_the_api_callable():
    import importlib
    import pkgutil
    for m in pkgutil.walk_packages(cg.__path__, "cornering."):
        importlib.import_module(m.name)
    for name in cg.__all__:
        obj = getattr(cg, name)
        assert not type(obj).__name__ == "module", name


# ---- 6-8. output files ---------------------------------------------------------------------

def test_6_bad_output_path_fails_before_the_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    t0 = time.perf_counter()
    proc = subprocess.run([str(BIN / "simulate"), "--bike", "venox", "--radius", "50", "--speed",
                           "20", "--csv", str(blocker / "x.csv")], capture_output=True, text=True)
    assert proc.returncode == 2 and "cannot write" in proc.stderr
    assert "settled" not in proc.stdout
    assert time.perf_counter() - t0 < 10


def test_6_a_set_of_outputs_is_written_whole_or_not_at_all(tmp_path):
    (tmp_path / "blocked").write_text("a file where a folder is wanted")
    with pytest.raises(OutputError):
        with Outputs() as out:
            write_text(tmp_path / "first.csv", "a,b\n")
            write_text(tmp_path / "blocked" / "second.csv", "c,d\n")
    assert not (tmp_path / "first.csv").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["blocked"]
    assert out.written == []


def test_7_errors_name_the_users_path_not_the_temporary_file(tmp_path):
    d = tmp_path / "a_folder.csv"
    d.mkdir()
    with pytest.raises(OutputError) as exc:
        write_text(d, "x")
    assert str(d) in str(exc.value) and ".tmp" not in str(exc.value)


def test_8_files_honour_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o640


# ---- 9-11. Ctrl-C, a killed main process, resume -----------------------------------------------

QUICK = textwrap.dedent("""\
    schema: cornering-scenarios/1
    scenarios:
      - {name: q1, bike: whipple, radius_m: 40, speed_mps: 10, tyre: magic-formula}
      - {name: q2, bike: venox, radius_m: 50, speed_mps: 20}
      - {name: q3, bike: venox, radius_m: 50, speed_mps: 20, turn: right}
      - {name: q4, bike: motorcycle1, radius_m: 100, speed_mps: 13}
      - {name: q5, bike: motorcycle1, radius_m: 100, speed_mps: 13, turn: right}
      - {name: q6, bike: grand-king, radius_m: 100, speed_mps: 13}
    """)


def _our_workers(session: int) -> list:
    """Processes of the sweep started as the leader of session ``session`` (its fork server and
    workers stay in that session), other than the leader itself."""
    out = subprocess.run(["ps", "-o", "pid=", "-s", str(session)], capture_output=True,
                         text=True).stdout
    return [p for p in out.split() if int(p) != session]


def _start(argv):
    return subprocess.Popen([str(BIN / "cornering"), *map(str, argv)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _first_row(p) -> str:
    """Block until the sweep reports its first finished scenario; that line."""
    for line in p.stderr:
        if line.startswith("[1/"):
            return line
    raise AssertionError("the sweep ended without reporting a scenario")


def test_9_ctrl_c_is_one_line_keeps_finished_rows_and_stops_workers(tmp_path):
    f = tmp_path / "quick.yaml"
    f.write_text(QUICK)
    out = tmp_path / "r.csv"
    p = _start(["validate", f, "--jobs", "2", "--csv", out])
    _first_row(p)
    os.killpg(p.pid, signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("error: validation interrupted")
    time.sleep(2)
    assert not _our_workers(p.pid)
    if "finished row" in last and "--resume" in last:
        rows = list(csv.DictReader(out.open()))
        assert rows and all(r["all_pass"] in ("true", "false") for r in rows)
        # 11: resume runs only the rest and writes every row once
        done = {r["scenario"] for r in rows}
        proc = cli("validate", f, "--jobs", "1", "--resume", out, "--quiet")
        assert proc.returncode == 0, proc.stderr
        assert f"{len(done)} of 6 scenarios already done" in proc.stderr
        names = [r["scenario"] for r in csv.DictReader(out.open())]
        assert sorted(names) == [f"q{i}" for i in range(1, 7)]


def test_10_workers_exit_when_the_main_process_is_killed(tmp_path):
    f = tmp_path / "quick.yaml"
    f.write_text(QUICK)
    p = subprocess.Popen([str(BIN / "cornering"), "validate", str(f), "--jobs", "2"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    _first_row(p)
    assert _our_workers(p.pid)
    p.kill()
    p.wait(timeout=10)
    p.stderr.close()
    deadline = time.time() + 10
    while _our_workers(p.pid) and time.time() < deadline:
        time.sleep(0.5)
    assert not _our_workers(p.pid)


def test_11_a_dying_scheduler_keeps_finished_results_and_names_the_cause(monkeypatch):
    pytest.importorskip("distributed")
    import socket

    import cornering.common.sweep as sweep
    from cornering.harness.scenario import load_scenarios
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    sched = subprocess.Popen([str(BIN / "dask"), "scheduler", "--port", str(port),
                              "--no-dashboard"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([str(BIN / "dask"), "worker", address, "--nworkers", "1",
                               "--nthreads", "1", "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        monkeypatch.setattr(sweep, "CONNECT_TIMEOUT_S", 20)
        items = load_scenarios(ROOT / "scenarios" / "crossval.yaml")[:4]

        def kill_scheduler(i, outcome):
            if sched.poll() is None:
                sched.kill()
        with pytest.raises(sweep.SweepError) as exc:
            cg.validate(items, scheduler=address, on_outcome=kill_scheduler)
        err = exc.value
        assert "scheduler" in str(err) and "NoneType" not in str(err)
        assert err.finished >= 1
        assert all(o is None or o.scenario.name == items[i].name
                   for i, o in enumerate(err.results))
    finally:
        for proc in (sched, worker):
            proc.kill()
            proc.wait()


# ---- 12. a bad scenario is a row; duplicates and bad tolerances refused --------------------

def test_12_scenario_file_rules(tmp_path):
    from cornering.harness.scenario import load_scenario_files, load_scenarios
    a = tmp_path / "a.yaml"
    a.write_text("schema: cornering-scenarios/1\nscenarios:\n"
                 "  - {name: same, bike: venox, radius_m: 50, speed_mps: 20}\n")
    b = tmp_path / "b.yaml"
    b.write_text(a.read_text())
    with pytest.raises(ModelError, match="also used in"):
        load_scenario_files([a, b])
    with pytest.raises(ModelError, match="given twice"):
        load_scenario_files([a, a])
    c = tmp_path / "c.yaml"
    c.write_text("schema: cornering-scenarios/1\nscenarios:\n"
                 "  - {name: neg, bike: venox, radius_m: 50, speed_mps: 20, "
                 "tolerances: {roll: {abs: -0.1}}}\n")
    (neg,) = load_scenarios(c)
    assert "must not be negative" in neg.error


def test_12_a_bar_in_a_reason_does_not_break_the_summary_table():
    from cornering.harness.scenario import Scenario
    from cornering.harness.validate import Outcome, outcome_row, summary_markdown
    from cornering.bike.variants import Posture
    sc = Scenario("x|y", "venox", 50.0, 20.0, None, "left", 5e-4, 60.0, "guess", Posture(), 0.0,
                  ())
    o = Outcome(sc, error="solver: a | b")
    md = summary_markdown([o], [outcome_row(o)], 1.0)
    line = next(ln for ln in md.splitlines() if ln.startswith("| x"))
    assert line.replace("\\|", "").count("|") == 11


# ---- 13. run-away inputs refused up front ----------------------------------------------------

def test_13_runaway_sizes_are_refused_quickly(capsys, tmp_path):
    t0 = time.perf_counter()
    code, _, err = run(capsys, "map", "--bike", "venox", "--out", tmp_path / "m", "--n-radius",
                       "100000", "--n-speed", "100000")
    assert code == 2 and "between 2 and" in err
    code, _, err = run(capsys, "map", "--bike", "venox", "--out", tmp_path / "m", "--n-radius",
                       "2000", "--n-speed", "2000")
    assert code == 2 and "points" in err
    code, _, err = run(capsys, "simulate", "--bike", "venox", "--radius", "50", "--speed", "20",
                       "--duration", "1e9")
    assert code == 2 and "duration" in err
    code, _, err = run(capsys, "simulate", "--bike", "venox", "--radius", "50", "--speed", "20",
                       "--dt", "1e-7")
    assert code == 2 and "dt must be at least" in err
    bomb = tmp_path / "bomb.yaml"
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 12):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    bomb.write_text("\n".join(lines) + "\n")
    with pytest.raises(ModelError, match="expand to more than"):
        read_yaml(bomb)
    assert time.perf_counter() - t0 < 5
    assert not (tmp_path / "m").exists()


# ---- 14. file encodings, shadowing folders, empty scheduler, --gui ---------------------------

def test_14_non_utf8_file_is_named(tmp_path):
    p = tmp_path / "latin.yaml"
    p.write_bytes(VENOX.read_bytes().replace(b"Venox 250", b"Venox \xe9"))
    with pytest.raises(ModelError, match="is not UTF-8") as exc:
        load_bike(p)
    assert str(p) in str(exc.value)


def test_14_a_folder_named_like_a_bike_does_not_shadow_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "venox").mkdir()
    assert load_bike("venox").name == "Venox 250"


def test_14_empty_scheduler_and_gui_without_display(capsys, monkeypatch):
    code, _, err = run(capsys, "validate", "--scheduler", "")
    assert code == 2 and "empty" in err
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, _, err = run(capsys, "simulate", "--bike", "venox", "--radius", "50", "--speed", "20",
                       "--gui")
    assert code == 2 and "display" in err


# ---- 15-17. columns, units, options and version ---------------------------------------------

UNIT_SUFFIXES = ("_s", "_deg", "_N", "_Nm", "_radps", "_mps", "_mps2", "_m", "_J")


def test_15_16_17_simulate_outputs_carry_units_options_and_version(tmp_path):
    csv_path, hist = tmp_path / "s.csv", tmp_path / "h.csv"
    proc = subprocess.run([str(BIN / "simulate"), "--bike", "venox", "--radius", "50",
                           "--speed", "20", "--json", "--csv", csv_path, "--history", hist,
                           "--init", "analytic", "--duration", "12"],
                          capture_output=True, text=True)
    assert proc.returncode in (0, 1), proc.stderr
    rec = json.loads(proc.stdout)
    assert "solver" in rec and "analytic" not in rec
    assert rec["options"]["init"] == "analytic" and rec["cornering_version"] == cg.__version__
    assert f"wrote {csv_path}" in proc.stderr and f"wrote {hist}" in proc.stderr
    header = hist.read_text().splitlines()[0].split(",")
    text_columns = {"bike", "turn", "init", "cornering_version", "git_commit"}
    assert all(c.endswith(UNIT_SUFFIXES) or c in text_columns for c in header), [
        c for c in header if not c.endswith(UNIT_SUFFIXES) and c not in text_columns]
    assert {"bike", "cornering_version", "git_commit", "dt_s"} <= set(header)
    (row,) = list(csv.DictReader(csv_path.open()))
    for key in ("dt_s", "init", "tyre_model", "rider_forward_m", "rider_up_m",
                "cornering_version", "git_commit", "solver_rigid_roll_deg"):
        assert row[key] not in ("", None), key
    assert row["init"] == "analytic"


def test_16_readme_documents_the_settled_csv_columns_in_order():
    from cornering.harness.validate import settled_columns
    text = (ROOT / "README.md").read_text()
    block = text.split("<!-- settled-columns -->")[1].split("<!-- /settled-columns -->")[0]
    documented = [c.strip(" `\n") for c in block.replace("\n", " ").split(",") if c.strip()]
    assert documented == settled_columns()


# ---- 20-22. impossible turns, progress, banners, pipes ---------------------------------------

def test_20_impossible_turn_is_one_line_on_stderr_and_no_table(capsys):
    code, out, err = run(capsys, "solve", "--bike", "venox", "--radius", "20", "--speed", "30")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "largest feasible speed" in err


def test_21_22_no_progress_or_banner_off_a_terminal_and_a_quiet_pipe(tmp_path):
    proc = subprocess.run([str(BIN / "simulate"), "--bike", "venox", "--radius", "50", "--speed",
                           "20", "--duration", "3"], capture_output=True, text=True)
    assert "pybullet build time" not in proc.stderr + proc.stdout
    assert "simulate:" not in proc.stderr            # no progress line off a terminal
    proc = subprocess.run(f"'{BIN / 'cornering'}' solve --bike venox --radius 50 --speed 20 "
                          "| head -1", shell=True, capture_output=True, text=True)
    assert proc.stderr == "" and proc.stdout.startswith("Venox 250")


# ---- 23-25. your own bike, citations, help ---------------------------------------------------

def test_23_new_bike_template_loads_with_own_tyre_and_rider_files(capsys, tmp_path):
    out = tmp_path / "mine" / "my_bike.yaml"
    code, _, err = run(capsys, "new-bike", "My Bike", "-o", out)
    assert code == 0, err
    bike = load_bike(out)
    assert bike.name == "My Bike" and not bike.corrections
    code, _, err = run(capsys, "new-bike", "My Bike", "-o", out)
    assert code == 2 and "exists" in err
    # files relative to the bike file
    models = ROOT / "models"
    (out.parent / "tyres.yaml").write_text((models / "tyres" / "seed_mf.yaml").read_text())
    (out.parent / "rider.yaml").write_text((models / "riders" / "lin_rider.yaml").read_text())
    text = out.read_text().replace("seed-mf/front", "tyres.yaml/front").replace(
        "seed-mf/rear", "tyres.yaml/rear").replace("body: lin-rider", "body: rider.yaml")
    out.write_text(text)
    mine = load_bike(out)
    assert mine.front_wheel.tyre_ref == "tyres.yaml/front" and mine.rider is not None
    assert cg.solve(mine, 50, speed=15).ok
    schema = (ROOT / "docs" / "bike-schema.md").read_text()
    import yaml
    data = yaml.safe_load((models / "templates" / "bike.yaml").read_text())

    def keys(d):
        for k, v in d.items():
            yield k
            if isinstance(v, dict):
                yield from keys(v)
    missing = [k for k in keys(data) if f"`{k}`" not in schema]
    assert not missing


def test_24_documents_cite_what_a_clone_has():
    offenders = []
    for p in list(ROOT.glob("*.md")) + list((ROOT / "models").rglob("*.yaml")) + list(
            (ROOT / "src").rglob("*.py")):
        if "shared/docs" in p.read_text() or "shared/seeds" in p.read_text():
            offenders.append(str(p.relative_to(ROOT)))
    assert not offenders
    for name in ("model", "seed-parameters", "pybullet-notes", "simulation-findings",
                 "references", "bike-schema"):
        assert (ROOT / "docs" / f"{name}.md").is_file()


def test_25_version_and_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and cg.__version__ in capsys.readouterr().out
    from cornering.cli import build_parser
    helps = {a.dest: a.help for a in build_parser()._subparsers._group_actions[0]
             .choices["validate"]._actions}
    assert "map" not in helps["jobs"]
    urdf = {a.dest: a.help for a in build_parser()._subparsers._group_actions[0]
            .choices["urdf"]._actions}
    assert urdf["output"] and "default" in urdf["rider"]
    proc = subprocess.run([str(BIN / "simulate"), "--help"], capture_output=True, text=True)
    assert proc.stdout.startswith("usage: simulate ") and "--roll" in proc.stdout


def test_25_compare_handles_a_bike_without_a_separable_rider(capsys, tmp_path):
    code, _, err = run(capsys, "compare", "--bike", "m1", "--out", tmp_path, "--speeds", "5:20")
    assert code == 0, err
    names = {p.name for p in tmp_path.iterdir()}
    assert "compare_bank.png" in names and "compare_posture.png" not in names
    assert "no posture study" in err


def test_read_yaml_cache_is_keyed_by_content_and_copies(tmp_path):
    """A parsed file is reused only for the same bytes: an edited file is read again, and a
    caller changing what it got does not change what the next caller gets (issue 17's cache)."""
    f = tmp_path / "m.yaml"
    f.write_text("a: {b: [1, 2]}\n", encoding="utf-8")
    first = read_yaml(f)
    first["a"]["b"].append(3)
    assert read_yaml(f) == {"a": {"b": [1, 2]}}
    f.write_text("a: {b: [5]}\n", encoding="utf-8")
    assert read_yaml(f) == {"a": {"b": [5]}}
    f.write_text("a: 1\na: 2\n", encoding="utf-8")          # an error is raised every time
    for _ in range(2):
        with pytest.raises(ModelError, match="duplicate key"):
            read_yaml(f)
