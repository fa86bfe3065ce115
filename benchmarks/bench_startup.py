#!/usr/bin/env python
"""CPU seconds of the CLI's start-up: ``--help``, ``list``, ``show``, ``schema vehicle``.

Each figure is the user+system CPU time of a fresh interpreter (``resource`` rusage of the
child), the median of ``--repeat`` runs, for two start-ups measured in the same run:

* ``lazy``  - ``rh_exudyn.cli.main(argv)`` as shipped: only the command being run is imported;
* ``eager`` - every command module imported first (``rh_exudyn.cli.build_parser()`` with no
  ``load``, which is what the CLI did at every start before the command table), then
  ``main(argv)``.

Plus the bare interpreter and ``import numpy`` for scale.  The machine is shared and
noisy: compare the two columns of one run, not figures across runs.  Exits 0 always.

    python benchmarks/bench_startup.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")
COMMANDS = (["--help"], ["list"], ["show", "compact_hatchback"], ["schema", "vehicle"])


def _driver(argv: list[str], eager: bool) -> str:
    return ("import sys\n"
            "import rh_exudyn.cli as cli\n"
            + ("cli.build_parser()\n" if eager else "")
            + "try:\n"
            f"    cli.main({argv!r})\n"
            "except SystemExit:\n"
            "    pass\n")


def cpu_seconds(code: str) -> float:
    """User + system CPU seconds of ``python -c CODE`` in a fresh interpreter."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=SRC),
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_cpu(code: str, repeat: int) -> float:
    cpu_seconds(code)  # warm the file cache and the .pyc files
    return statistics.median(cpu_seconds(code) for _ in range(repeat))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure, median (default 5)")
    args = parser.parse_args()
    repeat = max(1, args.repeat)
    print(f"load average at start: {os.getloadavg()[0]:.2f}; median of {repeat} runs, CPU s")
    print(f"{'python -c pass':<36}{median_cpu('pass', repeat):>8.3f}")
    print(f"{'python -c import numpy':<36}{median_cpu('import numpy', repeat):>8.3f}")
    print(f"{'command':<36}{'eager':>8}{'lazy':>8}")
    for argv in COMMANDS:
        eager = median_cpu(_driver(argv, True), repeat)
        lazy = median_cpu(_driver(argv, False), repeat)
        print(f"{'rh-exudyn ' + ' '.join(argv):<36}{eager:>8.3f}{lazy:>8.3f}")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
