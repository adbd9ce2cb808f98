"""The ``pongsearch`` command of a wheel: the command-line binary the wheel carries.

A wheel built by ``scripts/build-wheel`` holds the release binary of ``pongsearch`` (the
command line: ``train``, ``eval``, ``reproduce``, …) in ``pongsearch/_bin/``; the ``pongsearch``
console script runs it with its arguments. A developer install (``maturin develop``) has no
binary there: the script then says how to get one.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Optional

_BINARY = Path(__file__).resolve().parent / "_bin" / "pongsearch"


def bundled_binary() -> Optional[str]:
    """The command-line binary the installed wheel carries, or ``None`` (a developer install)."""
    return str(_BINARY) if os.access(_BINARY, os.X_OK) else None


def main() -> None:
    binary = bundled_binary()
    if binary is None:
        sys.stderr.write(
            "pongsearch: this install has no command-line binary (a developer install, or a "
            "wheel built without one): build it with `cargo build --release -p pong-cli`, or "
            "install a wheel made by scripts/build-wheel\n"
        )
        sys.exit(2)
    os.execv(binary, [binary, *sys.argv[1:]])


if __name__ == "__main__":
    main()
