"""Ray Tune and Ray drive ``pongsearch`` runs: each trial or unit is a command-line run.

Ray is the optional extra ``tune`` (``pip install "pongsearch-….whl[tune]"``; tested with ``ray[tune]==2.61.0``).
Nothing here imports Ray until it is called.

- :func:`trainable`: a Tune function trainable. Its config names one ``pongsearch train`` run
  (``kind``, ``env``, ``episodes``, ``seed`` and any hyperparameter of the run's ``--config``
  file, such as ``lr``, ``batch``, ``hidden``); it starts the run in a process group of its own
  with ``--progress jsonl``, reports every evaluation and checkpoint with ``tune.report`` (the
  checkpoint is the run directory), resumes from ``tune.get_checkpoint()`` when Tune restarts the
  trial, and stops the run's process group when Tune stops the trial (an ASHA early stop).
- :func:`cli_args`: the ``pongsearch`` arguments a trial's config stands for, to rerun a trial
  by hand (the trial's run is the same run, bit for bit).
- :func:`run_units`: every unit of ``pongsearch reproduce --list-units`` as Ray tasks, each once
  its needs are done (clock-bound units with a machine's CPUs to themselves), then the report
  by ``--from-units``.

Example (appendix A's grid with ASHA; ``examples/ray/appendix_a.py`` is the whole script)::

    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from pongsearch.tune import trainable

    tuner = tune.Tuner(
        trainable,
        param_space={"env": "small", "episodes": 500, "seed": 1,
                     "lr": tune.grid_search([1e-2, 1e-3, 1e-4]),
                     "batch": tune.grid_search([100, 250, 500]),
                     "hidden": tune.grid_search([[16], [32], [64]])},
        tune_config=tune.TuneConfig(metric="eval_mean_hits", mode="max",
                                    scheduler=ASHAScheduler(time_attr="episode", max_t=500)),
    )
    best = tuner.fit().get_best_result()
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
from collections import deque
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

__all__ = [
    "RUN_KEYS",
    "cli_args",
    "find_binary",
    "hyperparameters_toml",
    "list_units",
    "run_units",
    "trainable",
]

#: Keys of a trial's config that are not hyperparameters of the run's ``--config`` file.
RUN_KEYS = ("kind", "env", "episodes", "seed", "checkpoint_every", "args", "binary", "runs_dir")

#: The file of a Tune checkpoint that says which episode the run's checkpoint in it is after.
_CHECKPOINT_INFO = "tune-checkpoint.json"


def find_binary(binary: Optional[str] = None) -> str:
    """The ``pongsearch`` command-line binary: ``binary``, else ``$PONGSEARCH_BIN``, else the one
    an installed wheel carries, else the one on ``PATH``; raises ``FileNotFoundError`` saying
    how to get one."""
    from ._cli import bundled_binary

    env = os.environ.get("PONGSEARCH_BIN")
    for candidate in (binary, env, bundled_binary(), shutil.which("pongsearch")):
        if candidate:
            if not os.access(candidate, os.X_OK):
                raise FileNotFoundError(f"pongsearch binary {candidate!r} is not an executable file")
            return candidate
    raise FileNotFoundError(
        "no pongsearch binary: install a wheel made by scripts/build-wheel, or build it "
        "(cargo install --path crates/pong-cli) or set PONGSEARCH_BIN to its path"
    )


def _toml_value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"hyperparameter {key}={value!r} is not a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string is a JSON string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    raise TypeError(f"hyperparameter {key}={value!r}: a number, bool, string or list is needed")


def hyperparameters_toml(config: Mapping[str, Any]) -> str:
    """The ``--config`` file of a trial: every key of ``config`` but :data:`RUN_KEYS`, as TOML."""
    lines = []
    for key in sorted(config):
        if key in RUN_KEYS:
            continue
        if not key.replace("_", "").isalnum():
            raise ValueError(f"hyperparameter name {key!r}: letters, digits and _ only")
        lines.append(f"{key} = {_toml_value(key, config[key])}")
    return "".join(line + "\n" for line in lines)


def cli_args(config: Mapping[str, Any], out: str, config_file: Optional[str] = None) -> List[str]:
    """The ``pongsearch`` arguments (without the program) of the run a trial's ``config`` names,
    writing into ``out``; ``config_file`` is the path of its :func:`hyperparameters_toml`."""
    args = ["train", str(config.get("kind", "dvn"))]
    if "env" in config:
        args += ["--env", str(config["env"])]
    if "episodes" in config:
        args += ["--episodes", str(int(config["episodes"]))]
    args += ["--seed", str(int(config.get("seed", 0)))]
    if config_file is not None:
        args += ["--config", config_file]
    args += ["--checkpoint-every", str(int(config.get("checkpoint_every", 20)))]
    args += [str(a) for a in config.get("args", ())]
    args += ["--out", out]
    return args


def _copy_run(src: Path, dst: Path) -> None:
    """Copies the files of run directory ``src`` into ``dst`` (made empty first). Dot files are
    left out: the lock is the running process's, ``.name.XXXX.tmp`` a file being written."""
    if dst.exists():
        shutil.rmtree(dst)
    dst.mkdir(parents=True)
    for item in src.iterdir():
        if item.name.startswith("."):
            continue
        if item.is_dir():
            shutil.copytree(item, dst / item.name)
        else:
            shutil.copy2(item, dst / item.name)


def _signal_group(proc: subprocess.Popen, sig: int) -> bool:
    """Sends ``sig`` to the run's process group; False when the run has already ended."""
    if proc.poll() is not None:
        return False
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return False
    return True


def _snapshot(proc: subprocess.Popen, run_dir: Path, stage: Path, episode: int) -> Any:
    """A Tune checkpoint of the run directory as its checkpoint at ``episode`` left it: the run
    is paused (SIGSTOP) while its files are copied, so that none changes under the copy."""
    from ray import tune

    paused = _signal_group(proc, signal.SIGSTOP)
    try:
        _copy_run(run_dir, stage)
    finally:
        if paused:
            _signal_group(proc, signal.SIGCONT)
    (stage / _CHECKPOINT_INFO).write_text(json.dumps({"episode": episode}), encoding="utf-8")
    return tune.Checkpoint.from_directory(str(stage))


def _stop_group(proc: subprocess.Popen, grace_s: float = 30.0) -> None:
    """Stops the run's process group: SIGTERM (the run checkpoints and exits), then SIGKILL."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    except ProcessLookupError:
        pass


def _die_with_parent() -> None:
    """In the child, before exec: its own process group, and (Linux) SIGTERM when the thread
    that started it dies — Tune ends a stopped trial's worker without running its cleanup."""
    os.setpgrp()
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGTERM)


def trainable(config: Dict[str, Any]) -> None:
    """Ray Tune function trainable: one ``pongsearch train`` run (see the module's docs).

    Reports after every evaluation and checkpoint: ``episode``, ``env_frames``, ``hits`` (the
    episode's), ``mean_hits_last50``, ``eval_mean_hits`` (the latest evaluation's, NaN before
    the first), ``best_eval_hits`` and ``resumed_from`` (the episode the trial went on from,
    0 when it started afresh); the last report carries the finished run's directory, its
    ``result.json`` numbers under ``result/…``. A run that fails raises ``RuntimeError`` with
    its message, so that Tune retries the trial from its last checkpoint (``FailureConfig``).
    """
    from ray import tune

    ctx = tune.get_context()
    runs_dir = Path(config.get("runs_dir") or ctx.get_trial_dir())
    run_dir = runs_dir / f"run-{ctx.get_trial_id()}"
    stage = runs_dir / f"checkpoint-{ctx.get_trial_id()}"
    resumed_from = 0
    checkpoint = tune.get_checkpoint()
    if checkpoint is not None:
        with checkpoint.as_directory() as d:
            _copy_run(Path(d), run_dir)
            resumed_from = json.loads((Path(d) / _CHECKPOINT_INFO).read_text())["episode"]
        (run_dir / _CHECKPOINT_INFO).unlink(missing_ok=True)
    run_dir.mkdir(parents=True, exist_ok=True)
    hp = runs_dir / f"hp-{ctx.get_trial_id()}.toml"
    hp.write_text(hyperparameters_toml(config), encoding="utf-8")
    args = cli_args(config, str(run_dir), str(hp)) + ["--progress", "jsonl"]
    binary = find_binary(config.get("binary"))
    # The run's messages go to a file: a pipe nobody reads while the run goes on could fill.
    stderr = open(runs_dir / f"stderr-{ctx.get_trial_id()}.txt", "w+", encoding="utf-8")
    proc = subprocess.Popen(
        [binary, *args],
        stdout=subprocess.PIPE,
        stderr=stderr,
        text=True,
        preexec_fn=_die_with_parent,
        env={**os.environ, "CI": "true", "RAYON_NUM_THREADS": str(_trial_cpus(ctx))},
    )
    recent: deque = deque(maxlen=50)
    latest_eval, best_eval = math.nan, -math.inf
    last: Dict[str, Any] = {}
    # A report waits for the run's next line: the last episode's is the final report, made once
    # the run has written everything (a scheduler stops a trial that reaches its max_t at once).
    pending: Optional[tuple] = None
    try:
        assert proc.stdout is not None
        for line in proc.stdout:
            line = line.strip()
            if not line.startswith("{"):
                continue
            p = json.loads(line)
            if "episode" not in p:
                continue
            if pending is not None:
                tune.report(pending[0], checkpoint=pending[1])
                pending = None
            recent.append(p["hits"])
            if "eval_mean_hits" in p:
                latest_eval = p["eval_mean_hits"]
                best_eval = max(best_eval, latest_eval)
            last = {
                "episode": p["episode"],
                "env_frames": p["env_frames"],
                "hits": p["hits"],
                "mean_hits_last50": sum(recent) / len(recent),
                "eval_mean_hits": latest_eval,
                "best_eval_hits": best_eval if best_eval > -math.inf else math.nan,
                "resumed_from": resumed_from,
            }
            if "checkpoint" in p:
                pending = (last, _snapshot(proc, run_dir, stage, p["episode"]))
            elif "eval_mean_hits" in p:
                pending = (last, None)
        code = proc.wait()
        if code != 0:
            if pending is not None:  # the checkpoint a retry goes on from
                tune.report(pending[0], checkpoint=pending[1])
            stderr.seek(0)
            tail = stderr.read().strip().splitlines()[-5:]
            raise RuntimeError(f"pongsearch {' '.join(args)} exited with {code}: {' | '.join(tail)}")
        result = json.loads((run_dir / "result.json").read_text(encoding="utf-8"))
        final = {**last, **{f"result/{k}": v for k, v in result.items() if not isinstance(v, str)}}
        tune.report(final, checkpoint=_snapshot(proc, run_dir, stage, last.get("episode", 0)))
    finally:
        _stop_group(proc)
        stderr.close()


def _trial_cpus(ctx: Any) -> int:
    """The CPUs Tune gave the trial (1 when it does not say): the run's thread count."""
    try:
        return max(1, int(ctx.get_trial_resources().required_resources.get("CPU", 1)))
    except Exception:  # an older or newer Ray without these fields
        return 1


def list_units(flags: Sequence[str], units_dir: str, binary: Optional[str] = None) -> List[dict]:
    """``pongsearch reproduce FLAGS --list-units --units-dir UNITS_DIR``, parsed."""
    out = subprocess.run(
        [find_binary(binary), "reproduce", *flags, "--list-units", "--units-dir", units_dir],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def run_units(
    flags: Sequence[str],
    units_dir: str,
    out: str,
    binary: Optional[str] = None,
    cpus_per_unit: int = 1,
    on_done: Optional[Callable[[str, float], None]] = None,
) -> str:
    """Every unit of ``pongsearch reproduce FLAGS`` (``--quick``, ``--only …``) as a Ray task in
    ``units_dir`` (which every Ray node must see), each started once its needs are done, then
    ``--from-units`` into ``out``; returns the report's path. A clock-bound unit asks for all
    the CPUs of the cluster's largest node, so that it runs with a machine to itself.
    ``on_done(unit, seconds)`` hears of each unit as it ends. Needs ``ray.init()`` first.
    """
    import ray

    exe = find_binary(binary)
    units_dir, out = str(Path(units_dir).resolve()), str(Path(out).resolve())
    units = list_units(flags, units_dir, exe)
    node_cpus = max(int(n["Resources"].get("CPU", 1)) for n in ray.nodes() if n.get("Alive"))

    @ray.remote
    def unit_task(args: List[str], threads: int, *needs_done: float) -> float:
        import time

        t0 = time.monotonic()
        env = {**os.environ, "CI": "true", "RAYON_NUM_THREADS": str(threads)}
        done = subprocess.run([exe, *args], capture_output=True, text=True, env=env)
        if done.returncode != 0:
            raise RuntimeError(f"pongsearch {' '.join(args)}: {done.stderr.strip()}")
        return time.monotonic() - t0

    refs: Dict[str, Any] = {}
    for u in units:  # listed needs first
        cpus = node_cpus if u.get("timed") else cpus_per_unit
        refs[u["unit"]] = unit_task.options(num_cpus=cpus, name=u["unit"]).remote(
            u["args"], cpus, *[refs[n] for n in u["needs"]]
        )
    pending = {ref: name for name, ref in refs.items()}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        name = pending.pop(ready[0])
        seconds = ray.get(ready[0])
        if on_done is not None:
            on_done(name, seconds)
    subprocess.run(
        [exe, "reproduce", *flags, "--from-units", units_dir, "--out", out],
        check=True,
        capture_output=True,
        text=True,
    )
    return str(Path(out) / "report.md")
