"""Gait search on Ray: CMA-ES for the lowest cost of transport at a required
speed without a fall, each generation's walks on Ray workers.

    python examples/python/ray_search.py --workers 2 --generations 10 \
        --population 8 --seconds 4 --seed 0 --json out/ray_search.json

Starts a local Ray with --workers CPUs, or joins the cluster at RAY_ADDRESS
(then --workers is ignored: the cluster's CPUs are used). Writes the history
(--json: the default parameters' metrics, every candidate's parameters and
metrics per generation, the best) and a figure of best-so-far against
generation next to it (.svg). The same seed gives the same JSON with 1 or N
workers. --obstacles 0.015 walks every candidate over the same seeded slats
(up to 15 mm high) instead of flat ground; --min-margin 0 also requires
static stability at every tick. Needs ``pip install 'pyhexapod[ray,plot]'``.
"""

import argparse
import json
import os
import sys
from pathlib import Path

import pyhexapod as hx
from pyhexapod import search
from pyhexapod.distributed import RayRunner


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help="CPUs of the local Ray (default 2)")
    ap.add_argument("--generations", type=int, default=10)
    ap.add_argument("--population", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=4.0, help="length of each walk (s)")
    ap.add_argument("--seed", type=int, default=0, help="seeds CMA-ES and the walks' command noise")
    ap.add_argument("--speed", type=float, default=0.10, help="required forward speed (m/s)")
    ap.add_argument("--gait", default="tripod",
                    help=f"gait family: {', '.join(search.GAITS)} (the contralateral lag and the starting duty "
                    "factor; the duty factor is searched, so wave searches the tripod's family from duty 5/6)")
    ap.add_argument("--min-margin", type=float, default=None,
                    help="smallest static stability margin a walk must keep at every tick (m; default: none)")
    ap.add_argument("--obstacles", type=float, default=0.0,
                    help="walk over seeded slats up to this high (m, at most 0.03; default 0: flat ground)")
    ap.add_argument("--preset", default="accurate", help="physics preset: accurate, balanced or fast")
    ap.add_argument("--json", type=Path, default=Path("out/ray_search.json"))
    ap.add_argument("--no-figure", action="store_true", help="skip the figure (no matplotlib needed)")
    args = ap.parse_args()

    # Every argument is checked here, before Ray starts.
    try:
        start = search.GaitParams(speed_m_s=args.speed, gait=args.gait).validate()
        search.check_search(args.generations, args.population, args.seconds, args.seed, args.preset,
                            obstacles_m=args.obstacles)
        if args.workers < 1:
            raise hx.HexapodError(f"--workers must be >= 1, got {args.workers}")
    except (hx.HexapodError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    with RayRunner(None if os.environ.get("RAY_ADDRESS") else args.workers) as runner:
        print(f"Ray: {runner.workers} CPUs; {args.generations} generations of {args.population} "
              f"{args.seconds:g} s walks")
        history = search.search(
            generations=args.generations,
            population=args.population,
            seconds=args.seconds,
            seed=args.seed,
            start=start,
            preset=args.preset,
            min_margin_m=args.min_margin,
            obstacles_m=args.obstacles,
            runner=runner,
            progress=True,
        )

    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(history, indent=1) + "\n")
    d, b = history["default"], history["best"]
    print(f"default: objective {d['objective']:.4f}, speed {d['metrics']['speed_m_s']:.4f} m/s")
    print(f"best (generation {b['generation']}): objective {b['objective']:.4f}")
    for k, v in b["params"].items():
        print(f"  {k} = {v}")
    print(f"history: {args.json}")
    if not args.no_figure:
        from pyhexapod import plot

        fig_path = args.json.with_suffix(".svg")
        plot.search_history(history, fig_path)
        print(f"figure: {fig_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
