"""Every unit of `pongsearch reproduce` as a Ray task, each once its needs are done, then the
report built from their run directories by `--from-units`.

    pip install "ray[tune]==2.61.0"         # or the wheel with its extra: "pongsearch-….whl[tune]"
    python examples/ray/reproduce_units.py --units runs/units --out runs/report -- --quick

The flags after `--` are `reproduce`'s (`--quick`, `--only fig4.1,fig4.7`, `--seed 3`). Units
that play against the real clock ask for a whole machine's CPUs, so nothing else runs beside
them. With `--address auto` the tasks spread over a running Ray cluster (UNITS and OUT must be
on a file system every node sees). A unit already done is skipped, so rerunning after a crash
goes on where it stopped.
"""

import argparse
import time

import ray

from pongsearch.tune import run_units


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--units", default="runs/units", help="directory of the units' runs")
    p.add_argument("--out", default="runs/report", help="directory of the CSVs, plots and report")
    p.add_argument("--address", default=None, help="a Ray cluster to join (default: a local one)")
    p.add_argument("--binary", default=None, help="the pongsearch binary (default: PATH)")
    p.add_argument("flags", nargs="*", help="reproduce's flags, after --")
    a = p.parse_args()

    ray.init(address=a.address) if a.address else ray.init(include_dashboard=False)
    t0 = time.monotonic()
    report = run_units(
        a.flags,
        a.units,
        a.out,
        binary=a.binary,
        on_done=lambda unit, s: print(f"{time.monotonic() - t0:7.1f} s  {unit} done in {s:.1f} s"),
    )
    print(f"wrote {report}")


if __name__ == "__main__":
    main()
