"""Training curves of sweep directories, every job (a study's rows, or any `-m` sweeps).

    python -m analysis.studycurves runs/torque_cv2 runs/torque_v2 --out curves.png   # any sweeps
"""

from __future__ import annotations

import argparse
from pathlib import Path

from analysis.load.trainlog import sweep_curves
from analysis.render import studycurves


def curves_figure(sweeps: list[Path], path: Path, title: str) -> Path | None:
    """Every job of the given sweep directories drawn: one colour per sweep, and per gait where a
    sweep holds several; None if nothing was logged."""
    return studycurves.curves_figure(sweep_curves(sweeps), path, title)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.studycurves",
                                 description="training curves of sweep directories, every job")
    ap.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (hydra.sweep.dir of a -m run)")
    ap.add_argument("--out", type=Path, required=True, help="the PNG to write")
    ap.add_argument("--title", default="training curves, every seed")
    args = ap.parse_args(argv)
    missing = [str(d) for d in args.sweeps if not d.is_dir()]
    if missing:
        ap.error(f"not a directory: {', '.join(missing)}")
    drawn = curves_figure(args.sweeps, args.out, args.title)
    if drawn is None:
        ap.error("no training curves logged under " + ", ".join(map(str, args.sweeps)))
    print(drawn)


if __name__ == "__main__":
    main()
