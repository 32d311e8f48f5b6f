"""Regenerate the paper's figures (Fig 6-11 stance, Fig 14-17 walking) into ``out/reproduce_paper/``.

Each figure is drawn from the CSV written beside it. Same as
``afo-opt reproduce --out out/reproduce_paper``. Run: python examples/reproduce_paper.py
"""

from __future__ import annotations

from pathlib import Path

from afo_opt.reproduce import reproduce_paper


def main() -> None:
    out = Path("out") / "reproduce_paper"
    index = reproduce_paper(out, steps=10)
    for name, run in index["runs"].items():
        print(f"{name}: {run['status']} - {run['message']}")
    print(f"{len(index['figures'])} figures in {out}")


if __name__ == "__main__":
    main()
