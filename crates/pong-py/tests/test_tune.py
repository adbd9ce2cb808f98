"""pongsearch.tune under a local Ray cluster: a 4-trial grid of tiny DVN runs with ASHA, one
trial's process killed mid-run and resumed from its Tune checkpoint, and every trial's run the
same as the command-line run its config names."""

import csv
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")
from ray import tune  # noqa: E402
from ray.tune.schedulers import ASHAScheduler  # noqa: E402

from pongsearch import tune as ptune  # noqa: E402

EPISODES = 24


def binary():
    try:
        return ptune.find_binary()
    except FileNotFoundError as e:
        pytest.skip(str(e))


def rows(path):
    """A CSV's rows without its wall-clock columns (the only ones that differ run to run)."""
    with open(path, newline="", encoding="utf-8") as f:
        return [{k: v for k, v in r.items() if "wall" not in k} for r in csv.DictReader(f)]


def tables(root):
    """Every CSV under ``root`` by its relative path, as :func:`rows`."""
    return {str(p.relative_to(root)): rows(p) for p in sorted(Path(root).rglob("*.csv"))}


def direct_run(config, out):
    """The command-line run a trial's config names, run by hand."""
    hp = Path(out).with_suffix(".toml")
    hp.write_text(ptune.hyperparameters_toml(config), encoding="utf-8")
    args = ptune.cli_args(config, str(out), str(hp))
    subprocess.run([binary(), *args], check=True, capture_output=True, env={**os.environ, "CI": "1"})
    return Path(out)


class KillOnce(threading.Thread):
    """SIGKILLs the first trial's run process once it has written its first checkpoint, by the
    pid its run directory's lock file names."""

    def __init__(self, runs_dir):
        super().__init__(daemon=True)
        self.runs_dir = Path(runs_dir)
        self.killed = None
        self.done = threading.Event()

    def run(self):
        deadline = time.monotonic() + 600
        while not self.done.is_set() and time.monotonic() < deadline:
            for run in sorted(self.runs_dir.glob("run-*")):
                lock = run / ".lock"
                if (run / "train-state.safetensors").exists() and lock.exists():
                    pid = lock.read_text().strip()
                    if pid.isdigit():
                        try:
                            os.kill(int(pid), signal.SIGKILL)
                        except ProcessLookupError:
                            continue
                        self.killed = run.name[len("run-") :]
                        return
            time.sleep(0.02)


def assert_no_run_goes_on(runs_dir, wait_s=60):
    """Every run's lock is free (within ``wait_s``: a stopped run ends its episode first), so
    that no run process outlives its trial, ASHA's stopped ones included."""
    import fcntl

    deadline = time.monotonic() + wait_s
    for lock in sorted(Path(runs_dir).glob("run-*/.lock")):
        with open(lock, "a") as f:
            while True:
                try:
                    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    fcntl.flock(f, fcntl.LOCK_UN)
                    break
                except BlockingIOError:
                    assert time.monotonic() < deadline, f"{lock.parent.name} still runs"
                    time.sleep(0.1)


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield
    ray.shutdown()


def test_a_grid_with_asha_resumes_a_killed_trial_into_the_same_run(cluster, tmp_path):
    runs_dir = tmp_path / "runs"
    runs_dir.mkdir()
    space = {
        "kind": "dvn",
        "env": "small",
        "episodes": EPISODES,
        "seed": 7,
        "checkpoint_every": 4,
        "binary": binary(),
        "runs_dir": str(runs_dir),
        "eval_every": 4,
        "eval_episodes": 2,
        "eval_hit_cap": 15,
        "replay": 2000,
        "batch": 32,
        "lr": tune.grid_search([1e-3, 1e-2]),
        "hidden": tune.grid_search([[8], [16]]),
    }
    killer = KillOnce(runs_dir)
    killer.start()
    tuner = tune.Tuner(
        tune.with_resources(ptune.trainable, {"cpu": 1}),
        param_space=space,
        tune_config=tune.TuneConfig(
            metric="eval_mean_hits",
            mode="max",
            scheduler=ASHAScheduler(
                time_attr="episode", max_t=EPISODES, grace_period=8, reduction_factor=2
            ),
        ),
        run_config=tune.RunConfig(
            storage_path=str(tmp_path / "ray"),
            failure_config=tune.FailureConfig(max_failures=2),
            verbose=0,
        ),
    )
    grid = tuner.fit()
    killer.done.set()
    assert_no_run_goes_on(runs_dir)
    assert grid.num_errors == 0, [r.error for r in grid]
    assert len(grid) == 4
    assert killer.killed is not None, "no trial was killed"

    by_id = {r.metrics["trial_id"]: r for r in grid}
    killed = by_id[killer.killed]
    assert killed.metrics["resumed_from"] > 0, "the killed trial started afresh"

    # Every trial's run directory, however far it got (ASHA stops some), holds the first rows
    # of the uninterrupted command-line run its config names: the killed one too.
    for trial_id, result in by_id.items():
        direct = direct_run(result.config, tmp_path / f"direct-{trial_id}")
        run = runs_dir / f"run-{trial_id}"
        got, want = rows(run / "metrics.csv"), rows(direct / "metrics.csv")
        # A stopped run may have gone on a little before the stop reached it, never back.
        assert len(got) >= result.metrics["episode"]
        assert got == want[: len(got)], f"trial {trial_id} differs from its direct run"

    best = grid.get_best_result(metric="eval_mean_hits", mode="max", scope="last")
    assert best.metrics["episode"] == EPISODES
    direct = tmp_path / f"direct-{best.metrics['trial_id']}"
    with best.checkpoint.as_directory() as d:
        assert rows(Path(d) / "metrics.csv") == rows(direct / "metrics.csv")
        assert rows(Path(d) / "evals.csv") == rows(direct / "evals.csv")
        assert (Path(d) / "model.safetensors").read_bytes() == (
            direct / "model.safetensors"
        ).read_bytes()
    evals = rows(direct / "evals.csv")
    assert best.metrics["eval_mean_hits"] == pytest.approx(float(evals[-1]["mean_hits"]))


def test_the_units_of_an_experiment_run_as_ray_tasks_and_give_the_local_report(
    cluster, tmp_path
):
    flags = ["--smoke", "--only", "fig4.7", "--seed", "3"]
    done = []
    report = ptune.run_units(
        flags,
        str(tmp_path / "units"),
        str(tmp_path / "merged"),
        on_done=lambda unit, s: done.append(unit),
    )
    units = [u["unit"] for u in ptune.list_units(flags, str(tmp_path / "units"))]
    assert sorted(done) == sorted(units)
    subprocess.run(
        [binary(), "reproduce", *flags, "--out", str(tmp_path / "local")],
        check=True,
        capture_output=True,
        env={**os.environ, "CI": "1"},
    )
    assert Path(report).exists()
    merged, local = tables(tmp_path / "merged"), tables(tmp_path / "local")
    assert "fig4.7.csv" in merged and sorted(merged) == sorted(local)
    for name, table in merged.items():
        assert table == local[name], f"{name}: Ray's units and the local run differ"


def test_a_trial_config_is_the_command_line_it_stands_for(tmp_path):
    config = {"kind": "dqn", "env": "middle", "episodes": 9, "seed": 4, "lr": 0.5, "hidden": [4, 2]}
    assert ptune.hyperparameters_toml(config) == "hidden = [4, 2]\nlr = 0.5\n"
    assert ptune.cli_args(config, "OUT", "hp.toml") == [
        "train", "dqn", "--env", "middle", "--episodes", "9", "--seed", "4",
        "--config", "hp.toml", "--checkpoint-every", "20", "--out", "OUT",
    ]  # fmt: skip
    with pytest.raises(ValueError):
        ptune.hyperparameters_toml({"lr": float("nan")})
    with pytest.raises(ValueError):
        ptune.hyperparameters_toml({"bad key": 1})
