"""Runs the step benchmarks of Ship3DOF and Vessel6DOF and prints one table (information, not a test).

    python3 benchmarks/run_benchmarks.py [--steps 40000] [--runs 11] [--numpy-runs 3] [--models Ship3DOF ...]

For each model:
1. builds build/fmus/<Model>.fmu if it or its staging copy is missing
   (build_scripts/build_fmus.py --no-reference <Model>);
2. compiles benchmarks/bench_step.c with the FMU's staged physics sources and the release flags of
   vesselfmu.build into build/benchmarks/bench_step_<Model> and runs it with the model's scenario
   (bench_numpy.SCENARIOS): (a) the FMI path through the dlopen'ed release binary, (b) the plain C loop;
3. runs benchmarks/bench_numpy.py --model <Model>: the same scenario in numpy/scipy.
Then it prints time per step and the ratio to the plain C loop, the models side by side, and the
issue's two targets ("FMI path within 1.3x of the plain loop; at least 300x faster than the
numpy/scipy version") as PASS/MISS.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

REPOSITORY = Path(__file__).resolve().parent.parent
BENCHMARKS = Path(__file__).resolve().parent
sys.path.insert(0, str(REPOSITORY))
sys.path.insert(0, str(BENCHMARKS))

from bench_numpy import SCENARIOS  # noqa: E402

from vesselfmu.build import CFLAGS, RELEASE_FLAGS  # noqa: E402
from vesselfmu.variables import MODEL_DESCRIPTIONS, load_model  # noqa: E402

MODELS = ["Ship3DOF", "Vessel6DOF"]
FMI_TARGET = 1.3  # the FMI path at most this many times the plain loop
NUMPY_TARGET = 300.0  # the FMI path at least this many times faster than numpy/scipy
LABEL = 56  # width of the row labels
CELL = 22  # width of one model's column


def stage(model: str) -> Path:
    return REPOSITORY / "build" / "stage" / model


def shared_object(model: str) -> Path:
    return stage(model) / "binaries" / "linux64" / f"{model}.so"


def binary(model: str) -> Path:
    return REPOSITORY / "build" / "benchmarks" / f"bench_step_{model}"


def run(command: list[str], what: str) -> str:
    result = subprocess.run(command, cwd=REPOSITORY, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
        raise SystemExit(f"run_benchmarks: {what} failed: {' '.join(command)}")
    return result.stdout


def ensure_fmus(models: list[str]) -> None:
    missing = [m for m in models if not ((REPOSITORY / "build" / "fmus" / f"{m}.fmu").exists()
                                         and shared_object(m).exists()
                                         and (stage(m) / "sources" / f"{m}_variables.c").exists())]
    if missing:
        print(f"building {', '.join(missing)} ...", flush=True)
        run([sys.executable, "build_scripts/build_fmus.py", "--no-reference", *missing], "building the FMUs")


def compile_bench_step(model: str) -> list[str]:
    """The physics of the FMU (its [model] physics list), rk4.c and the generated table, without the FMI layer."""
    spec = load_model(MODEL_DESCRIPTIONS / f"{model}.toml")
    sources = stage(model) / "sources"
    physics = [Path(p).name for p in spec.physics_sources if p.endswith(".c")]
    c_sources = [*physics, "rk4.c", f"{model}_variables.c"]
    binary(model).parent.mkdir(parents=True, exist_ok=True)
    flags = [*CFLAGS, *RELEASE_FLAGS]
    command = ["cc", *flags, "-I", str(sources), "-o", str(binary(model)), str(BENCHMARKS / "bench_step.c"),
               *[str(sources / s) for s in c_sources], "-ldl", "-lm"]
    run(command, f"compiling bench_step.c for {model}")
    return flags


def measure(model: str, args: argparse.Namespace) -> tuple[dict[str, Any], dict[str, Any]]:
    scenario = SCENARIOS[model]
    c = json.loads(run([str(binary(model)), str(shared_object(model)), str(args.steps), str(args.runs),
                        *scenario.c_arguments(), "--json"], f"bench_step for {model}"))
    py = json.loads(run([sys.executable, str(BENCHMARKS / "bench_numpy.py"), "--model", model, "--fmu",
                         str(scenario.fmu), "--runs", str(args.numpy_runs), "--json"], f"bench_numpy.py for {model}"))
    return c, py


def time_text(ns: float) -> str:
    return f"{ns / 1000:.2f} us" if ns >= 1000 else f"{ns:.1f} ns"


def target_cell(value: str, ok: bool) -> str:
    return f"{value:>11} {'PASS' if ok else 'MISS':>8}"


def line(label: str, cells: list[str]) -> str:
    return f"  {label:<{LABEL}}" + "".join(f"{cell:>{CELL}}" for cell in cells)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=40000, help="steps per timed run of bench_step")
    parser.add_argument("--runs", type=int, default=11, help="timed runs per C path (median reported)")
    parser.add_argument("--numpy-runs", type=int, default=3, help="timed runs of the numpy/scipy version")
    parser.add_argument("--models", nargs="+", choices=MODELS, default=MODELS)
    args = parser.parse_args()
    models: list[str] = args.models

    ensure_fmus(models)
    results: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {}
    for model in models:
        flags = compile_bench_step(model)
        print(f"compiled {binary(model).relative_to(REPOSITORY)}: cc {' '.join(flags)} -ldl -lm; measuring ...",
              flush=True)
        results[model] = measure(model, args)

    first_c, first_py = results[models[0]]
    print()
    print(f"one communication step h = {first_c['h']:g} s; C: median of {first_c['runs']} runs x "
          f"{first_c['steps_per_run']} steps per path; numpy/scipy: median of {first_py['runs']} runs of the "
          "model's default experiment")
    print(line("", [f"{m:>{CELL - 2}}" for m in models]))
    print(line("path", [f"{'time/step':>11} {'vs plain':>8}" for _ in models]))

    def cells(get: Any) -> list[str]:
        out = []
        for m in models:
            c, py = results[m]
            ns = get(c, py)
            out.append("-" if ns is None else f"{time_text(ns):>11} {ns / c['plain_ns']['median']:8.2f}")
        return out

    def configuration(py: dict[str, Any], label: str) -> dict[str, Any] | None:
        return next((conf for conf in py["configurations"] if conf["label"] == label), None)

    labels = list(dict.fromkeys(conf["label"] for m in models for conf in results[m][1]["configurations"]))
    print(line("plain C loop (same physics + RK4, no FMI)", cells(lambda c, py: c["plain_ns"]["median"])))
    print(line("FMI 2.0 API: dlopen <Model>.so, Set/DoStep/GetReal", cells(lambda c, py: c["fmi_ns"]["median"])))
    print(line("FMU from Python: vesselfmu.runner.simulate (fmpy)",
               cells(lambda c, py: py["fmu_simulate_us_per_step"] * 1000)))
    for label in labels:
        def numpy_ns(c: dict[str, Any], py: dict[str, Any], label: str = label) -> float | None:
            conf = configuration(py, label)
            return None if conf is None else conf["us_per_step"] * 1000
        print(line(f"numpy/scipy solve_ivp RK45, {label}", cells(numpy_ns)))

    print()
    for m in models:
        c, py = results[m]
        print(f"{m}: {c['n_states']} states, {c['substeps']} RK4 substeps per step; inputs varied: "
              f"{', '.join(c['inputs'])}; {len(c['final_state'])} outputs read per step")
        print(f"  final outputs of the FMI path and the plain loop after {c['total_steps']} steps bitwise identical: "
              f"{'yes' if c['identical'] else 'NO (the comparison is not like for like)'}")
        for conf in py["configurations"]:
            e = conf["error_vs_fmu"]
            print(f"  numpy/scipy {conf['label']} (rtol {conf['rtol']:g}, atol {conf['atol']:g}) vs the FMU after "
                  f"{py['steps']} steps: {e['final_max_rel']:.1e} relative (final state, worst "
                  f"{e['final_worst_state']}), {e['run_max_rel']:.1e} (whole run); "
                  f"{conf['rhs_per_step']:.1f} rhs evaluations per step")

    print()
    print("targets (information, not a test):")
    overhead = {m: results[m][0]["fmi_ns"]["median"] / results[m][0]["plain_ns"]["median"] for m in models}
    print(line(f"FMI path within {FMI_TARGET:g}x of the plain loop",
               [target_cell(f"{overhead[m]:.3f}x", overhead[m] <= FMI_TARGET) for m in models]))
    for label in labels:
        row = []
        for m in models:
            c, py = results[m]
            conf = configuration(py, label)
            if conf is None:
                row.append("-")
                continue
            speedup = conf["us_per_step"] * 1000 / c["fmi_ns"]["median"]
            row.append(target_cell(f"{speedup:.0f}x", speedup >= NUMPY_TARGET))
        print(line(f"at least {NUMPY_TARGET:g}x faster than numpy/scipy, {label}", row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
