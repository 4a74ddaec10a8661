"""Builds every FMU of the catalogue into build/fmus/<Model>.fmu (FMI 2.0) and build/fmi3/<Model>.fmu (FMI 3.0).

    python build_scripts/build_fmus.py [--sanitize] [--no-reference] [--platform NAME ...] [--standard fmi2|fmi3]
                                       [Model ...]

--sanitize also builds each binary with AddressSanitizer and UBSan into build/sanitize/<Model>.so (FMI 3.0:
build/sanitize/fmi3/<Model>.so). --standard (repeatable) builds only FMI 2.0 or only FMI 3.0; by default both.
--platform (linux64, win64, darwin64; repeatable) chooses the binaries; by default all three, cross-compiled
with zig cc (pip install ziglang), or only linux64 with the system cc where zig is not installed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from vesselfmu.build import PLATFORMS, STANDARDS, BuildError, build_all, zig_available  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="*", help="FMUs to build (default: all)")
    parser.add_argument("--sanitize", action="store_true", help="also build ASan+UBSan binaries")
    parser.add_argument("--no-reference", action="store_true", help="skip the reference result CSV")
    parser.add_argument("--platform", action="append", default=[], choices=PLATFORMS,
                        help="binaries to build; repeat for more (default: all three with zig)")
    parser.add_argument("--standard", action="append", default=[], choices=STANDARDS,
                        help="FMI version to build; repeat for both (default: both)")
    args = parser.parse_args()
    if not args.platform and not zig_available():
        print("note: zig is not installed (python3 -m pip install ziglang): building linux64 only, with cc",
              file=sys.stderr)
    try:
        for built in build_all(args.models or None, sanitize=args.sanitize, reference=not args.no_reference,
                               platforms=args.platform or None, standards=args.standard or None):
            print(f"built {built.fmu.relative_to(Path.cwd()) if built.fmu.is_relative_to(Path.cwd()) else built.fmu}")
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
