"""Appendix A's grid through Ray Tune on any game: learning rate × batch × hidden neurons, one
`pongsearch train dvn` run a trial, ASHA stopping the weak ones on their greedy evaluations.

    pip install "ray[tune]==2.61.0"         # or the wheel with its extra: "pongsearch-….whl[tune]"
    python examples/ray/appendix_a.py --env small --workers 2 --out runs/appA

Each trial is a command-line run in OUT/runs/run-<trial id> (config.toml, metrics.csv, evals.csv,
checkpoints, result.json); `pongsearch.tune.cli_args(config, DIR)` reruns any one by hand, bit
for bit. With `--address auto` the trials spread over a running Ray cluster (OUT must then be on
a file system every node sees). Prints the best configuration, the wall time and how many trials
ASHA stopped, and writes OUT/trials.csv.
"""

import argparse
import csv
import time
from pathlib import Path

import ray
from ray import tune
from ray.tune.schedulers import ASHAScheduler

from pongsearch.tune import find_binary, trainable


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="small", help="a preset or a TOML file (any pongsearch --env)")
    p.add_argument("--episodes", type=int, default=500, help="training episodes a trial")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--workers", type=int, default=None, help="trials at once (default: CPUs)")
    p.add_argument("--address", default=None, help="a Ray cluster to join (default: a local one)")
    p.add_argument("--grace", type=int, default=100, help="episodes before ASHA may stop a trial")
    p.add_argument("--out", default="runs/appA", help="directory of the trials' runs")
    p.add_argument("--binary", default=None, help="the pongsearch binary (default: PATH)")
    a = p.parse_args()

    out = Path(a.out).resolve()
    (out / "runs").mkdir(parents=True, exist_ok=True)
    if a.address:
        ray.init(address=a.address)
    else:
        ray.init(num_cpus=a.workers, include_dashboard=False)
    space = {
        "kind": "dvn",
        "env": a.env,
        "episodes": a.episodes,
        "seed": a.seed,
        "binary": find_binary(a.binary),
        "runs_dir": str(out / "runs"),
        "lr": tune.grid_search([1e-2, 1e-3, 1e-4]),
        "batch": tune.grid_search([100, 250, 500]),
        "hidden": tune.grid_search([[16], [32], [64]]),
    }
    tuner = tune.Tuner(
        tune.with_resources(trainable, {"cpu": 1}),
        param_space=space,
        tune_config=tune.TuneConfig(
            metric="eval_mean_hits",
            mode="max",
            scheduler=ASHAScheduler(
                time_attr="episode", max_t=a.episodes, grace_period=a.grace, reduction_factor=3
            ),
        ),
        run_config=tune.RunConfig(
            name="appendix_a",
            storage_path=str(out / "ray"),
            failure_config=tune.FailureConfig(max_failures=2),
            verbose=1,
        ),
    )
    t0 = time.monotonic()
    grid = tuner.fit()
    wall = time.monotonic() - t0

    rows = []
    for r in grid:
        c, m = r.config, r.metrics
        rows.append(
            {
                "lr": c["lr"],
                "batch": c["batch"],
                "hidden": c["hidden"][0],
                "episodes": m.get("episode"),
                "stopped_early": m.get("episode", 0) < a.episodes,
                "eval_mean_hits": m.get("eval_mean_hits"),
                "best_eval_hits": m.get("best_eval_hits"),
                "mean_hits_last50": m.get("mean_hits_last50"),
                "trial_id": m.get("trial_id"),
            }
        )
    with open(out / "trials.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    best = grid.get_best_result(metric="eval_mean_hits", mode="max", scope="last")
    stopped = sum(r["stopped_early"] for r in rows)
    print(f"{len(rows)} trials in {wall:.0f} s; ASHA stopped {stopped} before {a.episodes} episodes")
    print(
        f"best: lr {best.config['lr']}, batch {best.config['batch']}, hidden {best.config['hidden']}"
        f" — {best.metrics['eval_mean_hits']:.2f} greedy hits at episode {best.metrics['episode']}"
    )
    print(f"wrote {out / 'trials.csv'}; runs in {out / 'runs'}")


if __name__ == "__main__":
    main()
