"""The vesselfmu command: the catalogue, a model's variables, building FMUs and running one.

    vesselfmu list
    vesselfmu info Ship3DOF
    vesselfmu build [Model ...] [--sanitize] [--platform linux64 --platform win64 ...] [--standard fmi3]
                    [--cross-check]
    vesselfmu simulate Ship3DOF --stop-time 60 --start tau_u=3 --start wind_speed=5 --output-file out.csv
    vesselfmu manoeuvre turning-circle MarinerShip --rudder 35 --side starboard
    vesselfmu campaign examples/campaign_path_following.toml --workers 2
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .build import BUILD_DIR, FMU_DIR, PLATFORMS, STANDARDS, BuildError, build_all, zig_available
from .codegen.documentation import table_rows
from .manoeuvres import cli as manoeuvres_cli
from .spelling import closest
from .variables import ModelSpec, load_all


def _catalogue() -> dict[str, ModelSpec]:
    return {spec.identifier: spec for spec in load_all()}


def _spec(identifier: str) -> ModelSpec:
    catalogue = _catalogue()
    if identifier not in catalogue:
        close = closest(identifier, catalogue)
        hint = f"did you mean {close}? " if close else ""
        raise SystemExit(f"vesselfmu: no FMU {identifier!r}; {hint}the catalogue has {', '.join(catalogue)}")
    return catalogue[identifier]


def _print_table(header: Sequence[str], rows: Sequence[Sequence[str]], out: object = sys.stdout) -> None:
    widths = [max(len(str(x)) for x in column) for column in zip(header, *rows, strict=True)]
    for row in [header, ["-" * w for w in widths], *rows]:
        print("  ".join(str(x).ljust(w) for x, w in zip(row, widths, strict=True)).rstrip(), file=out)


def command_list(_: argparse.Namespace) -> int:
    rows = [(s.identifier, s.title, s.documentation.get("doc_vessel", "").split(",")[0].split(" (")[0])
            for s in _catalogue().values()]
    _print_table(("FMU", "model", "default vessel"), rows)
    return 0


def command_info(args: argparse.Namespace) -> int:
    spec = _spec(args.model)
    print(f"{spec.identifier}: {spec.title}\n{spec.description}\n")
    rows = [(r.name, r.causality, r.unit, r.start if len(r.start) < 40 else r.start[:37] + "...", r.description)
            for r in table_rows(spec)]
    _print_table(("variable", "causality", "unit", "start", "description"), rows)
    return 0


def command_build(args: argparse.Namespace) -> int:
    if not args.platform and not zig_available():
        print("vesselfmu: zig is not installed (python3 -m pip install ziglang): building linux64 only, with cc",
              file=sys.stderr)
    try:
        built = build_all(args.models or None, sanitize=args.sanitize, platforms=args.platform or None,
                          standards=args.standard or None)
        for b in built:
            print(f"built {b.fmu}")
        if args.cross_check:
            from .cross_check import write_tree

            root = BUILD_DIR / "cross-check"
            fmi2 = [b.fmu for b in built if b.standard == "fmi2"]  # the layout of the FMI 2.0 cross-check
            write_tree(fmi2, root)
            print(f"cross-check layout of {len(fmi2)} FMU(s) in {root / 'fmus'}")
    except (BuildError, ValueError) as e:
        print(f"vesselfmu: {e}", file=sys.stderr)
        return 1
    return 0


def _parse_start(items: Sequence[str]) -> dict[str, float]:
    values = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            values[name.strip()] = float(value)
        except ValueError:
            raise SystemExit(f"vesselfmu: --start {item!r}: write NAME=VALUE, for example --start tau_u=2.5") from None
    return values


def command_simulate(args: argparse.Namespace) -> int:
    from fmpy.util import write_csv

    from .runner import FMUError, simulate

    path = Path(args.model) if args.model.endswith(".fmu") else FMU_DIR / f"{_spec(args.model).identifier}.fmu"
    if not path.exists():
        raise SystemExit(f"vesselfmu: {path} does not exist; build it with: vesselfmu build {path.stem}")
    try:  # the times the command line leaves out are the FMU's DefaultExperiment's
        result = simulate(path, stop_time=args.stop_time, step_size=args.step_size,
                          start_values=_parse_start(args.start), input=args.input_file, outputs=args.output or None)
    except (FMUError, KeyError, ValueError, OSError) as e:
        print(f"vesselfmu: {e}", file=sys.stderr)
        return 1
    if args.output_file:
        write_csv(args.output_file, result)
    else:  # the lines fmpy's write_csv writes: names quoted, each value as str() gives it for its dtype
        print(",".join(f'"{name}"' for name in result.dtype.names))
        for row in result:
            print(",".join(str(value) for value in row))
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="vesselfmu", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="the FMU catalogue").set_defaults(run=command_list)
    info = sub.add_parser("info", help="an FMU's variables with units and defaults")
    info.add_argument("model")
    info.set_defaults(run=command_info)
    build = sub.add_parser("build", help="build FMUs into <build>/fmus/ (FMI 2.0) and <build>/fmi3/ (FMI 3.0): "
                           "$VESSELFMU_BUILD_DIR, else build/ of the checkout or, for an installed package, of "
                           "the current directory")
    build.add_argument("models", nargs="*", help="default: all")
    build.add_argument("--sanitize", action="store_true", help="also build ASan + UBSan binaries")
    build.add_argument("--platform", action="append", default=[], choices=PLATFORMS,
                       help="binaries to build; repeat for more (default: all three where zig is installed, "
                            "else linux64)")
    build.add_argument("--standard", action="append", default=[], choices=STANDARDS,
                       help="FMI version to build; repeat for both (default: both, fmi2 and fmi3)")
    build.add_argument("--cross-check", action="store_true",
                       help="also lay the FMI 2.0 FMUs out as fmi-cross-check wants them, with reference results, "
                            "in build/cross-check/")
    build.set_defaults(run=command_build)
    sim = sub.add_parser("simulate", help="run one FMU (a catalogue name or a path to an .fmu); CSV out")
    sim.add_argument("model")
    sim.add_argument("--stop-time", type=float, help="default: the FMU's DefaultExperiment")
    sim.add_argument("--step-size", type=float, help="communication step; default: the DefaultExperiment's")
    sim.add_argument("--start", action="append", default=[], metavar="NAME=VALUE",
                     help="a start value of a parameter, input or state; repeat for more")
    sim.add_argument("--input-file", help="CSV with a time column and input columns, as fmpy reads it: continuous "
                     "inputs interpolated between rows, a repeated time a step")
    sim.add_argument("--output", action="append", default=[], metavar="NAME", help="record only these outputs")
    sim.add_argument("--output-file", help="default: standard output")
    sim.set_defaults(run=command_simulate)
    manoeuvres_cli.add_parser(sub)
    from .campaign.command import add_parser as add_campaign

    add_campaign(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
