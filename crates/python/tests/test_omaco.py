"""The Python package against the `omaco` command and the model's own claims."""

import json
import math
import pathlib
import threading

import numpy as np
import pytest

import omaco
from conftest import run_cli

BUILTIN = "paper-complete-10"


def cli_plan(cli, tmp_path, *args):
    """Runs `omaco solve ARGS --out FILE --quiet` and returns the plan file's JSON."""
    out = tmp_path / "cli.plan.json"
    r = run_cli(cli, "solve", *args, "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


def cli_error(cli, *args):
    r = run_cli(cli, *args)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    line = r.stderr.strip()
    assert line.startswith("omaco: error: "), line
    return line[len("omaco: error: "):]


def assert_same_plan(plan, doc):
    assert plan.paths.tolist() == [u["path"] for u in doc["uavs"]]
    m = plan.metrics
    assert m["j1"] == doc["metrics"]["j1"]
    assert m["j2"] == doc["metrics"]["j2"]
    assert m["j"] == doc["metrics"]["j"]
    assert m["min_entropy"] == doc["metrics"]["min_entropy"]
    assert plan.planner == doc["planner"]["name"]
    assert plan.seed == doc["planner"]["seed"]
    assert plan.params == doc["planner"]["params"]


# --- results equal the CLI's ----------------------------------------------------------


def test_default_solve_equals_cli(cli, tmp_path):
    """The done-when line: the built-in scenario, seed 1, the paper's 15 x 200 OMACO."""
    plan = omaco.solve(omaco.Scenario.builtin(BUILTIN), seed=1)
    doc = cli_plan(cli, tmp_path, "--seed", "1")
    assert_same_plan(plan, doc)
    assert plan.planner == "omaco"
    assert plan.history["constructions"] == 3000
    assert plan.metrics["feasible"]
    # The whole file is the same, byte for byte, as `omaco solve` writes it.
    assert json.loads(plan.to_json()) == doc


@pytest.mark.parametrize(
    "planner, params, flags",
    [
        ("aco", {"ants": 5, "iterations": 20}, ["--ants", "5", "--iterations", "20"]),
        ("omaco", {"ants": 4, "iterations": 10}, ["--ants", "4", "--iterations", "10"]),
        ("random", {"rollouts": 30}, ["--rollouts", "30"]),
        ("markov", {"rollouts": 10}, ["--rollouts", "10"]),
        ("cyclic", {}, []),
        ("greedy-overdue", {}, []),
    ],
)
def test_planners_equal_cli(cli, tmp_path, root, planner, params, flags):
    path = root / "configs" / "scenarios" / "paper-incomplete-15.toml"
    sc = omaco.Scenario.from_toml(path)
    plan = omaco.solve(sc, planner, seed=3, **params)
    doc = cli_plan(cli, tmp_path, str(path), "--planner", planner, "--seed", "3", *flags)
    assert_same_plan(plan, doc)


def test_threads_do_not_change_the_plan():
    sc = omaco.Scenario.builtin(BUILTIN)
    a = omaco.solve(sc, seed=5, iterations=10, threads=1)
    b = omaco.solve(sc, seed=5, iterations=10, threads=2)
    assert np.array_equal(a.paths, b.paths)
    c = omaco.solve(sc, seed=6, iterations=10, threads=1)
    assert not np.array_equal(a.paths, c.paths)


def test_every_planner_runs_and_passes_the_checker():
    sc = omaco.Scenario.builtin(BUILTIN)
    names = omaco.planner_names()
    assert {"omaco", "aco", "random", "cyclic"} <= set(names)
    for name in names:
        params = {"ants": 2, "iterations": 2} if name in ("omaco", "aco") else {}
        plan = omaco.solve(sc, name, seed=1, **params)
        assert plan.planner == name
        assert plan.paths.shape == (sc.uavs, sc.steps)
        assert plan.check() == plan.metrics["violations"]


def test_scenario_views(root):
    sc = omaco.Scenario.builtin(BUILTIN)
    assert sc.name == BUILTIN
    assert sc.task_count == 10 and sc.uavs == 3 and sc.steps == 500
    assert sc.step_seconds == 5.0
    assert sc.positions.shape == (sc.node_count, 2)
    assert sc.periods.shape == (10,)
    assert sc.periods[0] == 370.0
    assert len(sc.edges) == 45
    assert sc.solver["ants"] == 15
    assert sc.graph_edges.max() < sc.node_count
    # The TOML reads back to the same scenario.
    again = omaco.Scenario.from_toml(sc.to_toml())
    assert again.to_toml() == sc.to_toml()
    assert np.array_equal(again.positions, sc.positions)


def test_from_graph_equals_the_same_file():
    nodes = {"a": (0.0, 0.0), "b": (120.0, 0.0), "c": (120.0, 80.0), "d": (0.0, 80.0)}
    edges = [("a", "b"), ("b", "c"), ("c", "d"), ("d", "a"), ("a", "c")]
    sc = omaco.Scenario.from_graph(
        nodes, edges, {"a": 100, "b": 120, "c": 100, "d": 150}, uavs=2, start="a", steps=60
    )
    text = """name = "graph"
[world]
segment_length = 40.0
speed = 8.0
[fleet]
uavs = 2
start = "a"
[horizon]
steps = 60
[cost]
weight = 0.6
reading = "paper"
[graph]
edges = [{ a = "a", b = "b" }, { a = "b", b = "c" }, { a = "c", b = "d" },
         { a = "d", b = "a" }, { a = "a", b = "c" }]
[[nodes]]
id = "a"
x = 0.0
y = 0.0
period = 100.0
[[nodes]]
id = "b"
x = 120.0
y = 0.0
period = 120.0
[[nodes]]
id = "c"
x = 120.0
y = 80.0
period = 100.0
[[nodes]]
id = "d"
x = 0.0
y = 80.0
period = 150.0
"""
    file_sc = omaco.Scenario.from_toml(text)
    assert sc.to_toml() == file_sc.to_toml()
    a = omaco.solve(sc, seed=2, ants=3, iterations=5)
    b = omaco.solve(file_sc, seed=2, ants=3, iterations=5)
    assert np.array_equal(a.paths, b.paths)
    # Positional nodes get ids "0".."n-1"; starts give the fleet size.
    sq = omaco.Scenario.from_graph(
        [(0, 0), (80, 0), (80, 80), (0, 80)], "complete", 200.0, starts=[0, 2], steps=50
    )
    assert sq.labels == ["0", "1", "2", "3"] and sq.uavs == 2
    assert sq.starts.tolist() == [0, 2]


def test_import_patrolling_sim_equals_cli(cli, tmp_path, root):
    path = root / "configs" / "maps" / "patrolling_sim" / "grid.graph"
    sc = omaco.Scenario.import_patrolling_sim(path, uavs=2, steps=300, scale=100.0, period=900.0)
    out = tmp_path / "grid.toml"
    r = run_cli(cli, "import-graph", str(path), "--uavs", "2", "--steps", "300",
                "--scale", "100", "--period", "900", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert omaco.Scenario.from_toml(out).to_toml() == sc.to_toml()


# --- bad input raises -----------------------------------------------------------------


def test_bad_scenario_raises_the_cli_message(cli, tmp_path, root):
    text = (root / "configs" / "scenarios" / "paper-complete-10.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("period = 370.0", "period = -5.0", 1))
    with pytest.raises(omaco.ScenarioError) as e:
        omaco.Scenario.from_toml(bad)
    assert str(e.value) == cli_error(cli, "solve", str(bad), "--out", str(tmp_path / "x.json"))
    assert "nodes[0].period" in str(e.value) and str(bad) in str(e.value)
    assert isinstance(e.value, ValueError) and isinstance(e.value, omaco.OmacoError)

    typo = tmp_path / "typo.toml"
    typo.write_text(text.replace("[world]", "[world]\nsped = 3", 1))
    with pytest.raises(omaco.ScenarioError) as e:
        omaco.Scenario.from_toml(typo)
    assert str(e.value) == cli_error(cli, "solve", str(typo), "--out", str(tmp_path / "x.json"))
    assert "typo.toml:" in str(e.value) and "sped" in str(e.value)


def test_missing_and_text_inputs_raise():
    with pytest.raises(omaco.ScenarioError, match="no-such.toml: no such file"):
        omaco.Scenario.from_toml("no-such.toml")
    with pytest.raises(omaco.ScenarioError, match=r"^<string>:1: "):
        omaco.Scenario.from_toml("name = [\n")
    with pytest.raises(omaco.ScenarioError, match="no built-in scenario"):
        omaco.Scenario.builtin("paper-nothing")
    with pytest.raises(TypeError):
        omaco.Scenario.from_toml(42)


def test_bad_graph_values_raise_with_keys():
    nodes = [(0, 0), (80, 0), (80, 80)]
    with pytest.raises(omaco.ScenarioError, match=r"^from_graph: fleet\.start: .*\"x\""):
        omaco.Scenario.from_graph(nodes, "complete", 100.0, uavs=1, start="x", steps=50)
    with pytest.raises(omaco.ScenarioError, match=r"^from_graph: nodes\[1\]\.period: "):
        omaco.Scenario.from_graph(nodes, "complete", [100.0, -1.0, 100.0], uavs=1, start=0,
                                  steps=50)
    with pytest.raises(omaco.ScenarioError, match=r"^from_graph: graph\.edges\[0\]\.b: "):
        omaco.Scenario.from_graph(nodes, [(0, 7), (1, 2)], 100.0, uavs=1, start=0, steps=50)
    with pytest.raises(omaco.ScenarioError, match="3 periods for 2 nodes|2 periods for 3 nodes"):
        omaco.Scenario.from_graph(nodes, "complete", [1.0, 2.0], uavs=1, start=0, steps=50)
    with pytest.raises(omaco.ScenarioError, match="fleet"):
        omaco.Scenario.from_graph(nodes, "complete", 100.0, uavs=1, steps=50)
    with pytest.raises(TypeError):
        omaco.Scenario.from_graph([(0, "a")], "complete", 100.0, uavs=1, start=0, steps=5)


def test_bad_planner_and_parameters_raise(cli, tmp_path):
    sc = omaco.Scenario.builtin(BUILTIN)
    with pytest.raises(omaco.PlannerError) as e:
        omaco.solve(sc, "simulated-annealing")
    cli_msg = cli_error(cli, "solve", "--planner", "simulated-annealing",
                        "--out", str(tmp_path / "x.json"))
    # The CLI names the flag, Python the argument; the rest is the same message.
    assert cli_msg.startswith("--planner: ")
    assert str(e.value) == "planner: " + cli_msg[len("--planner: "):]
    with pytest.raises(omaco.PlannerError, match="ants"):
        omaco.solve(sc, ants=0)
    with pytest.raises(omaco.PlannerError, match="ants"):
        omaco.solve(sc, ants=-3)
    with pytest.raises(omaco.PlannerError, match="does not take rollouts"):
        omaco.solve(sc, "omaco", rollouts=5)
    with pytest.raises(omaco.PlannerError, match="does not take ants"):
        omaco.solve(sc, "random", ants=5)
    with pytest.raises(TypeError, match="unexpected keyword argument 'antz'"):
        omaco.solve(sc, antz=5)
    with pytest.raises(TypeError):
        omaco.solve(sc, alpha="big")
    with pytest.raises(ValueError):
        omaco.solve(sc, threads=0)


def test_bad_plan_files_raise_the_cli_message(cli, tmp_path):
    broken = tmp_path / "broken.plan.json"
    broken.write_text('{"format": "omaco-plan/1", "scenario": ')
    with pytest.raises(omaco.PlanFileError) as e:
        omaco.Plan.load(broken)
    assert str(e.value) == cli_error(cli, "verify", str(broken))
    other = tmp_path / "other.plan.json"
    doc = json.loads(omaco.solve(omaco.Scenario.builtin(BUILTIN), iterations=2).to_json())
    doc["format"] = "omaco-plan/9"
    other.write_text(json.dumps(doc))
    with pytest.raises(omaco.PlanFileError) as e:
        omaco.Plan.load(other)
    assert str(e.value) == cli_error(cli, "verify", str(other))
    with pytest.raises(omaco.PlanFileError, match="no such file"):
        omaco.Plan.load(tmp_path / "none.json")
    with pytest.raises(omaco.PlanFileError, match="does not exist"):
        omaco.solve(omaco.Scenario.builtin(BUILTIN), iterations=1).save(
            tmp_path / "no-folder" / "p.json")


# --- files ----------------------------------------------------------------------------


def test_plan_round_trips_through_a_file(tmp_path):
    plan = omaco.solve(omaco.Scenario.builtin("paper-incomplete-15"), seed=4, iterations=15)
    path = tmp_path / "p.plan.json"
    plan.save(path)
    back = omaco.Plan.load(str(path))
    assert np.array_equal(back.paths, plan.paths)
    assert back.to_json() == plan.to_json()
    assert back.metrics["j"] == plan.metrics["j"]
    assert back.mismatches() == []
    assert back.history is None and plan.history is not None
    assert np.array_equal(back.positions, plan.positions)
    assert back.labels == plan.labels


def test_a_cli_plan_file_loads(cli, tmp_path):
    doc = cli_plan(cli, tmp_path, "--seed", "2", "--iterations", "10")
    plan = omaco.Plan.load(tmp_path / "cli.plan.json")
    assert_same_plan(plan, doc)
    assert plan.check() == []


# --- the model from Python ------------------------------------------------------------


def test_evaluate_agrees_with_the_plans_metrics():
    sc = omaco.Scenario.builtin(BUILTIN)
    plan = omaco.solve(sc, seed=7, iterations=20)
    again = omaco.evaluate(sc, plan.paths)
    from_list = omaco.evaluate(sc, plan.paths.tolist())
    recomputed = plan.evaluate()
    for m in (again.metrics, from_list.metrics, recomputed):
        for key in ("j1", "j2", "j", "min_entropy", "feasible", "swaps", "violations"):
            assert m[key] == plan.metrics[key], key
        assert np.array_equal(m["entropies"], plan.metrics["entropies"])
        for col, values in plan.metrics["per_node"].items():
            assert np.array_equal(np.asarray(m["per_node"][col]), np.asarray(values)), col
    assert again.planner == "python"
    # J = w J1 + (1 - w) J2 with J2 = 1 / min entropy.
    m = plan.metrics
    assert math.isclose(m["j2"], 1 / m["min_entropy"])
    assert math.isclose(m["j"], sc.weight * m["j1"] + (1 - sc.weight) * m["j2"])
    assert math.isclose(m["min_entropy"], m["entropies"].min())


def task_route(sc, a, b):
    """Generalised nodes after `a` up to `b` along the edge a-b (its virtual nodes, then b)."""
    adj = {}
    for u, v in sc.graph_edges.tolist():
        adj.setdefault(u, []).append(v)
        adj.setdefault(v, []).append(u)
    for first in adj[a]:
        route, prev, cur = [first], a, first
        while cur >= sc.task_count:
            nxt = [w for w in adj[cur] if w != prev][0]
            route.append(nxt)
            prev, cur = cur, nxt
        if cur == b:
            return route
    raise AssertionError(f"no edge {a}-{b}")


def square(period):
    # 80 m sides, 40 m segments: one virtual node per side, a lap of 8 steps (40 s).
    return omaco.Scenario.from_graph(
        [(0, 0), (80, 0), (80, 80), (0, 80)],
        [(0, 1), (1, 2), (2, 3), (3, 0)],
        period,
        uavs=1,
        start=0,
        steps=40,
    )


def lap_plan(sc):
    path = [0]
    cycle = [0, 1, 2, 3, 0]
    while len(path) < sc.steps:
        for a, b in zip(cycle, cycle[1:]):
            path.extend(task_route(sc, a, b))
    return [path[: sc.steps]]


def test_a_pure_python_plan_is_checked_correctly():
    sc = square(100.0)
    paths = lap_plan(sc)
    plan = omaco.evaluate(sc, paths)
    assert plan.check() == [] and plan.feasible
    table = plan.metrics["per_node"]
    # Each corner is revisited every 8 steps of 5 s: every period is 40 s, none overdue.
    assert table["max_period"].tolist() == [40.0] * 4
    assert plan.metrics["j1"] == 0.0
    # Periods that never vary have no entropy: J2 and J are infinite.
    assert plan.metrics["min_entropy"] == 0.0 and math.isinf(plan.metrics["j"])
    # Periods of 30 s: every corner is 10 s overdue.
    tight = omaco.evaluate(square(30.0), paths)
    assert tight.metrics["per_node"]["overdue"].tolist() == [10.0] * 4
    assert tight.metrics["j1"] > 0.0


def test_broken_python_plans_are_reported():
    sc = square(100.0)
    good = lap_plan(sc)

    def constraints(paths):
        return {v["constraint"] for v in omaco.evaluate(sc, paths).check()}

    jump = [list(good[0])]
    jump[0][5] = 0  # a jump across the square, not along an edge
    assert "6" in constraints(jump)
    bad = omaco.evaluate(sc, jump).check()
    assert any(v["constraint"] == "6" and v["uav"] == 1 for v in bad)
    assert not omaco.evaluate(sc, jump).metrics["feasible"]
    assert "4" in constraints([good[0][:-3]])  # too short
    assert "4" in constraints([good[0][:-1] + [999]])  # no such node
    assert "5" in constraints([good[0][2:] + good[0][:2]])  # not at the start
    assert "4" in constraints([good[0], good[0]])  # more paths than UAVs
    two = omaco.Scenario.from_graph(
        [(0, 0), (80, 0), (80, 80), (0, 80)], [(0, 1), (1, 2), (2, 3), (3, 0)], 100.0,
        starts=[0, 2], steps=40)
    same = lap_plan(two)[0]
    assert "2" in {v["constraint"] for v in omaco.evaluate(two, [same, same]).check()} or \
        "5" in {v["constraint"] for v in omaco.evaluate(two, [same, same]).check()}
    with pytest.raises(ValueError, match=r"paths\[0\]\[1\]"):
        omaco.evaluate(sc, [[0, -1, 2]])
    with pytest.raises(ValueError):
        omaco.evaluate(sc, [[0, 1.5]])
    with pytest.raises(TypeError):
        omaco.evaluate(sc, 5)
    # A ragged plan shows its short path padded with -1.
    ragged = omaco.evaluate(sc, [good[0][:10]])
    assert ragged.paths.shape == (1, 10)


def test_progress_callback_and_its_errors():
    sc = omaco.Scenario.builtin(BUILTIN)
    seen = []
    omaco.solve(sc, iterations=12, progress=lambda i, n, j: seen.append((i, n, j)))
    assert [i for i, _, _ in seen] == list(range(1, 13))
    assert all(n == 12 for _, n, _ in seen)
    bests = [j for _, _, j in seen]
    assert bests == sorted(bests, reverse=True)

    def boom(i, n, j):
        raise RuntimeError(f"stop at {i}")

    with pytest.raises(RuntimeError, match="stop at 1"):
        omaco.solve(sc, iterations=5, progress=boom)


def test_the_gil_is_released_while_planning():
    """Another Python thread runs while the planner works: a counter advances between
    the planner's first and last progress calls."""
    sc = omaco.Scenario.builtin(BUILTIN)
    counter = [0]
    marks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            counter[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        omaco.solve(sc, iterations=100, threads=1, progress=lambda i, n, j: marks.append(counter[0]))
    finally:
        done.set()
        t.join()
    assert len(marks) == 100
    assert marks[-1] - marks[0] > 1000
