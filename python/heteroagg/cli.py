"""Command line interface: ``heteroagg <command> ...`` (argparse subcommands)."""

from __future__ import annotations

import argparse
import sys


def _add_efficiency_map(sub) -> None:
    p = sub.add_parser(
        "efficiency-map",
        help="two-particle aggregation cross section and efficiency (SPEC §5, paper Fig. 3)",
    )
    p.add_argument("--psi-alpha", type=float, required=True, help="surface potential of α, mV")
    p.add_argument("--psi-beta", type=float, required=True, help="surface potential of β, mV")
    p.add_argument("--shear-rate", type=float, default=None, help="shear rate, 1/s (default 10)")
    p.add_argument("--grid", type=int, default=20, help="nodes per side (default 20)")
    p.add_argument("--threads", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--adaptive", action="store_true", help="bisect the capture boundary")
    p.add_argument("--integrator", choices=("implicit", "explicit"), default="implicit")
    p.add_argument("--out", default=None, help="write the node table to this parquet file")
    p.add_argument("--plot", default=None, help="save the map figure to this file (png, pdf)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_efficiency_map)


def _run_efficiency_map(args) -> int:
    from dataclasses import replace

    from tqdm import tqdm

    from heteroagg.config import PhysicalParams
    from heteroagg.efficiency import efficiency_map
    from heteroagg.encounter import DemOptions

    params = PhysicalParams()
    if args.shear_rate is not None:
        params = replace(params, shear_rate=args.shear_rate)
    total = None if args.adaptive else args.grid * args.grid
    bar = tqdm(total=total, unit="node", disable=args.no_progress, file=sys.stderr)
    last = [0]

    def progress(done, _total):
        bar.update(done - last[0] if done >= last[0] else done)
        last[0] = done

    m = efficiency_map(
        args.psi_alpha * 1e-3,
        args.psi_beta * 1e-3,
        params,
        grid=args.grid,
        threads=args.threads,
        adaptive=args.adaptive,
        options=DemOptions(integrator=args.integrator),
        progress=progress,
        chunks=max(4, args.grid // 2),
    )
    bar.close()
    err = "" if m.efficiency_error is None else f" ± {m.efficiency_error:.4f}"
    print(
        f"psi_alpha = {args.psi_alpha:+g} mV, psi_beta = {args.psi_beta:+g} mV: "
        f"efficiency = {m.efficiency:.4f}{err}  ({m.counts}, {m.wall_s:.2f} s)"
    )
    if args.out:
        m.write_parquet(args.out)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ax = m.plot()
        ax.figure.tight_layout()
        ax.figure.savefig(args.plot, dpi=150)
        plt.close(ax.figure)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="heteroagg",
        description="Shear-induced heteroaggregation of oppositely charged colloids",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_efficiency_map(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as e:
        parser.exit(2, f"heteroagg: error: {e}\n")
    except KeyboardInterrupt:
        parser.exit(130, "heteroagg: interrupted\n")


if __name__ == "__main__":
    sys.exit(main())
