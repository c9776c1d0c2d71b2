"""The scene suite's verdicts (bench/scenes.py, doc/performance.md "Scenes"): each row's
verdict against the goal of 1.5x less Pair time than the stock style, and "floor-bound"
where the stock style's Pair time is less than 1.5x that of pair_style zero in the same
deck, so that not even a loop of no cost could meet the goal, and "a run off its core"
where a compared run's CPU use (LAMMPS' "% CPU use") is below CPU_USE_OFF_CORE.  Each verdict
is shown to flip when its number crosses its threshold."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import scenes  # noqa: E402


def ratio(x):
    return (x, x, x)


def row(judged, stock_over_floor=None, cpu_use_min=1.0):
    return {"scene": "mixer", "phase": "pour", "ranks": 1, "stock": "hooke_history", "steps": 10, "atoms": 1,
            "neighbours": 1, "contacts": 0, "contact_fraction": 0.0, "pair_ours": ratio(1.0),
            "pair_stock": ratio(judged), "loop_ours": ratio(1.0), "loop_stock": ratio(1.0),
            "ratio_pair": None if judged is None else ratio(judged), "ratio_loop": ratio(1.0),
            "pair_floor": ratio(0.5), "ratio_above_floor": ratio(2.0),
            "stock_over_floor": None if stock_over_floor is None else ratio(stock_over_floor),
            "cpu_use_min": cpu_use_min}


def test_the_goal_verdict_flips_at_the_goal_and_at_one():
    below, above = scenes.GOAL * (1 - 1e-9), scenes.GOAL * (1 + 1e-9)
    assert scenes.verdict(row(above)) == "yes"
    assert scenes.verdict(row(below)) == "no, faster"
    assert scenes.verdict(row(1 - 1e-9)) == "no, slower"
    assert scenes.verdict(row(None)) == "-"


def test_floor_bound_flips_where_the_stock_time_crosses_goal_times_the_floor():
    below, above = scenes.GOAL * (1 - 1e-9), scenes.GOAL * (1 + 1e-9)
    assert scenes.verdict(row(1.2, below)) == f"no, faster; floor-bound (at most {below:.2f}x)"
    assert scenes.verdict(row(1.2, above)) == "no, faster"
    # a met goal is never called floor-bound (the floor cannot then be above stock / GOAL)
    assert scenes.verdict(row(1.6, below)) == "yes"


def test_a_run_off_its_core_is_named_below_the_cpu_use_threshold():
    below, above = scenes.CPU_USE_OFF_CORE * (1 - 1e-9), scenes.CPU_USE_OFF_CORE * (1 + 1e-9)
    assert scenes.verdict(row(1.6, cpu_use_min=above)) == "yes"
    assert scenes.verdict(row(1.6, cpu_use_min=below)) == \
        f"yes; a run off its core (CPU use {100 * below:.0f} %)"
    assert scenes.verdict(row(1.6, cpu_use_min=None)) == "yes"    # a log without the line


def test_the_summary_counts_the_rows_by_their_numbers():
    meta = {"date": "d", "host": "h", "cpu": "c", "version": "v", "git": "g", "repeats": 1}
    text = scenes.tables_markdown([row(1.6, 3.2), row(1.2, 1.4, 0.5), row(0.9, 1.8)], meta)
    assert "Goal met in 1 of 3" in text
    assert "ours slower in 1" in text
    assert "in 1 of those not met" in text
    assert "a run off its core in 1" in text
    assert "zero Pair (s)" in text and "above the floor" in text
    text = scenes.tables_markdown([row(1.2, 1.6)], meta)
    assert "in 0 of those not met" in text
    assert "a run off its core in 0" in text


def test_a_scene_run_several_times_per_repeat_says_so_with_its_own_pair_times():
    """The sentence on a scene run runs_per_repeat times in each repeat: only where it is more
    than one, with the run count and the range of our Pair times taken from the rows."""
    fast, slow = dict(row(1.6), pair_ours=(0.0031, 0.003, 0.004)), dict(row(1.6), pair_ours=(0.0194, 0.019, 0.02))
    meta = {"date": "d", "host": "h", "cpu": "c", "version": "v", "git": "g", "repeats": 3,
            "runs_per_repeat": {"mixer": 5}}
    text = scenes.tables_markdown([fast, slow], meta)
    assert "Run 5 times in each repeat (15 runs of each style): its phases take 3.1-19.4 ms" in text
    meta["runs_per_repeat"] = {"mixer": 1}
    assert "times in each repeat" not in scenes.tables_markdown([fast, slow], meta)
    del meta["runs_per_repeat"]    # a results file of the suite before runs_per_repeat
    assert "times in each repeat" not in scenes.tables_markdown([fast, slow], meta)
