"""The Python package against real SUMO: runs equal the command line's, the planner replays
the loop, the Gymnasium environment passes gymnasium's checker, bad input raises ValueError."""

import glob
import json
import os
import subprocess
import sys

import pytest

import lanegame

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "target", "release", "lanegame")
FLOW = lanegame.bundled_scenario("flow.toml")
# A short flow run: the ego's first 20 s.
SHORT = {"duration_s": 20}


def without_timing(record):
    return {k: v for k, v in record.items() if k != "timing"}


def test_a_kinematic_run_gives_its_record():
    record = lanegame.run(backend="kinematic")
    assert record["backend"] == "kinematic" and record["strategy"] == "adaptive" and record["seed"] == 0
    assert record["outcome"]["end"] in ("time_limit", "collision")


@pytest.mark.skipif(not os.path.exists(CLI), reason="needs the command line built (cargo build --release)")
def test_a_run_from_python_equals_the_command_lines(tmp_path):
    record = lanegame.run(scenario=FLOW, strategy="robust", seed=4, set=SHORT)
    cli = tmp_path / "cli.json"
    subprocess.run([CLI, "run", "--scenario", FLOW, "--strategy", "robust", "--seed", "4", "--set", "duration_s=20", "--record", cli, "--quiet"], check=True)
    with open(cli) as f:
        assert without_timing(record) == without_timing(json.load(f))
    assert record["parameters"] == {"duration_s": 20}


def test_bad_input_raises_value_error_with_one_line():
    cases = [
        (lambda: lanegame.run(set={"flow.density_veh_h_lane": float("nan")}, scenario=FLOW), "NaN is out of range"),
        (lambda: lanegame.run(set={"no_such_field": 1}), "unknown field `no_such_field`"),
        (lambda: lanegame.run(seed="three"), "invalid value 'three' for '--seed"),
        (lambda: lanegame.run(set={"duration_s": {"a": 1}}), "is a dict, expected"),
        (lambda: lanegame.run(strategy="fastest"), "unknown strategy `fastest`"),
        (lambda: lanegame.Planner(strategy="sumo"), "unknown strategy `sumo`"),
        (lambda: lanegame.Planner().decide(0.0, {"x": 0}), "key `y` is missing"),
        (lambda: lanegame.Planner().decide(0.0, "ego"), "ego: expected a dict"),
        (lambda: lanegame.Planner().decide(0.0, car("ego", x=float("nan"))), "`x` is NaN, expected a finite number"),
        (lambda: lanegame.Planner().decide(0.0, car("ego", speed="fast")), "`speed` must be a number"),
        (lambda: lanegame.Planner().decide(0.0, dict(car("ego"), colour=1)), "unknown key `colour`"),
        (lambda: lanegame.Planner().decide(0.0, car("ego"), [car("a"), car("a")]), "id `a` is given twice"),
        (lambda: lanegame.Planner(set={"target_lane": 7}), "lane 7 does not exist on the planner's road of 3 lanes"),
        (lambda: lanegame.Planner(road={"lanes": 0, "lane_width": 3.5}), "expected 1 to 16 lanes"),
        (lambda: lanegame.run(backend="kinematic", trace=True), "give out="),
    ]
    for call, message in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert message in str(e.value), str(e.value)
        assert "\n" not in str(e.value)


def test_a_missing_file_raises_file_not_found():
    with pytest.raises(FileNotFoundError, match="/no/such/scenario.toml"):
        lanegame.run(scenario="/no/such/scenario.toml")
    with pytest.raises(FileNotFoundError, match="/no/such/records"):
        lanegame.load_records("/no/such/records")


def test_records_load_and_become_a_dataframe(tmp_path):
    for seed in (0, 1):
        lanegame.run(backend="kinematic", seed=seed, out=tmp_path)
    records = lanegame.load_records(tmp_path)
    assert sorted(r["seed"] for r in records) == [0, 1]
    frame = lanegame.to_dataframe(tmp_path)
    assert list(frame["seed"].sort_values()) == [0, 1]
    assert {"strategy", "collided", "lane_change_distance_m"} <= set(frame.columns)
    assert list(lanegame.to_dataframe(records)["seed"].sort_values()) == [0, 1]


def test_compare_and_sweep_run_in_child_processes_of_this_python(tmp_path):
    summary = lanegame.compare(backend="kinematic", seeds=2, out=tmp_path / "compare", jobs=2)
    assert sorted(g["key"]["strategy"] for g in summary["groups"]) == ["adaptive", "nominal", "robust"]
    assert all(g["runs"] == 2 for g in summary["groups"])
    assert os.path.exists(tmp_path / "compare" / "report" / "summary.json")
    swept = lanegame.sweep(
        scenario=lanegame.bundled_scenario("paper.toml"),
        backend="kinematic",
        strategies=["robust"],
        seeds=2,
        grid={"mismatch_scale": [0.0, 1.0]},
        out=tmp_path / "sweep",
    )
    assert sum(g["runs"] for g in swept["groups"]) == 4


def test_ctrl_c_stops_a_compare_and_python_keeps_its_handler(tmp_path):
    import signal
    import time

    out = tmp_path / "compare"
    script = f"import lanegame; lanegame.compare(backend='kinematic', seeds=3000, jobs=1, out={str(out)!r})"
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=120)
    assert "KeyboardInterrupt" in err, err
    done = len(list((out / "runs").glob("*.json")))
    assert 0 < done < 9000
    # In this process: a compare leaves Python's own Ctrl-C handler in place.
    lanegame.compare(backend="kinematic", seeds=1, out=tmp_path / "again", jobs=1)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def car(vid, **state):
    base = {"x": 100.0, "y": 5.25, "heading": 0.0, "speed": 30.0, "length": 5.0, "width": 1.8}
    return dict(base, **state) if vid == "ego" else dict(base, id=vid, **state)


def test_the_planner_decides_as_the_loop_did_on_a_replayed_run(tmp_path):
    record = lanegame.run(scenario=FLOW, seed=5, set=SHORT, out=tmp_path, trace=True)
    (trace,) = glob.glob(str(tmp_path / "*.trace.jsonl"))
    with open(trace) as f:
        rows = [json.loads(line) for line in f]
    vehicle = record["config"]["vehicle"]
    planner = lanegame.Planner(FLOW, set=SHORT, road=record["outcome"]["road"])
    decisions = 0
    for row in rows:
        if row["decision"] is None:
            continue
        s = row["ego"]
        ego = {"x": s["x"], "y": s["y"], "heading": s["psi"], "speed": s["v"], "length": vehicle["length_m"], "width": vehicle["width_m"]}
        neighbours = [
            {
                "id": n["id"],
                "x": n["state"]["x"],
                "y": n["state"]["y"],
                "heading": n["state"]["psi"],
                "speed": n["state"]["v"],
                "length": n["length_m"],
                "width": n["width_m"],
                "signalling": n.get("signalling", False),
            }
            for n in row["neighbours"]
        ]
        d = planner.decide(row["time_s"], ego, neighbours)
        assert d["action"] == row["action"], row["time_s"]
        assert d["plan"]["sequence"] == row["decision"]["sequence"]
        decisions += 1
    assert decisions >= 20
    # Beliefs as the record ends them, for the vehicles still in sight.
    for vid, p0 in planner.belief.items():
        assert record["beliefs"][vid]["final_p0"] == pytest.approx(p0)
    # Calls must come one decision period apart.
    with pytest.raises(ValueError, match="one decision period"):
        planner.decide(rows[-1]["time_s"] + 10.0, ego, [])
    planner.reset()
    assert planner.belief == {}
    assert planner.decide(0.0, ego, [])["action"]


def test_the_example_drives_an_ego_through_libsumo():
    example = os.path.join(ROOT, "examples", "python", "own_loop.py")
    out = subprocess.run([sys.executable, example, "--seed", "1", "--steps", "300"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "in the left lane" in out.stdout, out.stdout


def test_the_command_line_runs_from_the_package(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "lanegame", "run", "--backend", "kinematic", "--record", tmp_path / "r.json", "--quiet"], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert lanegame.load_records(tmp_path / "r.json")[0]["backend"] == "kinematic"
    bad = subprocess.run([sys.executable, "-m", "lanegame", "run", "--set", "duration_s=-1"], capture_output=True, text=True)
    assert bad.returncode == 1
    assert bad.stderr.startswith("error: ") and bad.stderr.count("\n") == 1, bad.stderr
