"""nav4d.planning: scenarios from dicts and files, plans as arrays, the CLI's figures."""

import json

import numpy as np
import pytest

import nav4d

def corridor(**extra):
    d = {
        "map": {"resolution": 0.5, "origin": [0.0, 0.0], "grid": ["." * 20] * 8},
        "robot": {"radius": 0.2, "max_speed": 0.8, "max_accel": 1.0},
        "start": [0.75, 2.0],
        "goal": [9.25, 2.0],
        "obstacles": [{"id": "crosser", "radius": 0.3, "waypoints": [[0.0, 5.0, 3.9], [20.0, 5.0, 0.1]]}],
    }
    d.update(extra)
    return d


def test_plan_from_a_dict_reaches_the_goal_clear_of_the_obstacle():
    s = nav4d.planning.scenario_from_dict(corridor())
    assert s.obstacle_count == 1 and s.start == (0.75, 2.0)
    p = nav4d.planning.plan(s)
    traj = p["trajectory"]
    assert traj.shape[1] == 5
    np.testing.assert_allclose(traj[-1, 1:3], [9.25, 2.0], atol=0.01)
    np.testing.assert_allclose(traj[-1, 3:5], [0.0, 0.0], atol=1e-9)
    assert p["max_speed"] <= 0.8 + 1e-9
    assert p["min_clearance_dynamic_m"] >= 0.1 - 1e-9  # the default safety distance
    # The obstacle's position at each sample, from the scenario, is clear of the robot.
    for t, x, y, _, _ in traj[:: max(1, len(traj) // 50)]:
        o = s.obstacle_positions(float(t))[0]
        assert np.hypot(x - o[0], y - o[1]) >= 0.2 + 0.3 + 0.1 - 1e-6


def test_random_plan_equals_the_cli(cli, tmp_path):
    cli("plan", "--random", 20, "--size", 64, "--seed", 3, "--out", tmp_path)
    expected = json.loads((tmp_path / "plan.json").read_text())
    s = nav4d.planning.random_scenario(size=64, obstacles=20, seed=3)
    p = nav4d.planning.plan(s)
    assert p["arrival_time"] == pytest.approx(expected["arrival_time_s"], abs=1e-12)
    assert p["length_m"] == pytest.approx(expected["length_m"], abs=1e-12)
    assert p["expansions"] == expected["expansions"]
    # The written scenario reads back as the same problem.
    s.write(tmp_path / "s.json")
    p2 = nav4d.planning.plan(nav4d.planning.read_scenario(tmp_path / "s.json"))
    assert p2["arrival_time"] == pytest.approx(p["arrival_time"], abs=1e-9)


def test_scenario_mistakes_name_the_field():
    with pytest.raises(nav4d.ParseError) as e:
        nav4d.planning.scenario_from_dict(corridor(robt={}))
    assert e.value.field == "robt" and "unknown field" in str(e.value)
    with pytest.raises(nav4d.ParseError, match="start"):
        nav4d.planning.scenario_from_dict(corridor(start="left"))
    with pytest.raises(nav4d.DataError, match="goal"):
        nav4d.planning.scenario_from_dict(corridor(goal=[99.0, 2.0]))
    with pytest.raises(nav4d.InvalidArgument, match="unknown setting 'planer'"):
        nav4d.planning.plan(nav4d.planning.scenario_from_dict(corridor()), planer="astar")


def test_no_path_raises_no_result():
    walled = corridor()
    walled["map"]["grid"] = ["." * 9 + "#" + "." * 10] * 8
    with pytest.raises(nav4d.NoResult, match="no plan"):
        nav4d.planning.plan(nav4d.planning.scenario_from_dict(walled))
