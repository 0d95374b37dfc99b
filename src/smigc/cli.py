"""Command-line interface: thin layer that parses, calls the API and writes files."""

from __future__ import annotations

import argparse
import json
import sys

from smigc import __version__


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump on stdout
        self.exit(2, f"smigc: error: {message}\n")


def _cmd_trim(args) -> int:
    from smigc.f16.trim import trim

    result = trim(
        args.speed, args.altitude, gamma_deg=args.gamma, turn_rate_dps=args.turn_rate, xcg=args.xcg, tables=args.tables
    )
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    kind = "coordinated turn" if result.turn_rate_dps else "wings-level flight"
    rows = [
        ("speed", f"{result.speed_mps:.3f}", "m/s"),
        ("altitude", f"{result.altitude_m:.3f}", "m"),
        ("flight-path angle", f"{result.gamma_deg:.4f}", "deg"),
        ("turn rate", f"{result.turn_rate_dps:.4f}", "deg/s"),
        ("c.g.", f"{result.xcg:.3f}", "cbar"),
        ("throttle", f"{result.throttle:.6f}", "-"),
        ("engine power", f"{result.power_pct:.4f}", "%"),
        ("elevator", f"{result.elevator_deg:.6f}", "deg"),
        ("aileron", f"{result.aileron_deg:.6f}", "deg"),
        ("rudder", f"{result.rudder_deg:.6f}", "deg"),
        ("angle of attack", f"{result.alpha_deg:.6f}", "deg"),
        ("sideslip", f"{result.beta_deg:.6f}", "deg"),
        ("roll", f"{result.roll_deg:.6f}", "deg"),
        ("pitch", f"{result.pitch_deg:.6f}", "deg"),
        ("residual", f"{result.residual_norm:.2e}", "max |xdot|"),
    ]
    print(f"F-16 trim, {kind} ({result.tables} tables)")
    width = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"  {name:<{width}}  {value:>14}  {unit}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="smigc", description="Integrated guidance and control of a chasing F-16 (SMIGC vs PPG/DI).")
    parser.add_argument("--version", action="version", version=f"smigc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("trim", help="trim the F-16 for steady level, climbing or turning flight")
    p.add_argument("--speed", type=float, required=True, help="true airspeed, m/s")
    p.add_argument("--altitude", type=float, required=True, help="altitude, m")
    p.add_argument("--turn-rate", type=float, default=0.0, help="turn rate, deg/s, positive right (default 0)")
    p.add_argument("--gamma", type=float, default=0.0, help="flight-path angle, deg (default 0)")
    p.add_argument("--xcg", type=float, default=0.35, help="c.g. as a fraction of the mean chord (default 0.35)")
    p.add_argument("--tables", choices=("textbook", "aerobench"), default="textbook")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_trim)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``smigc`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"smigc: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"smigc: error: {exc}", file=sys.stderr)
        return 2
