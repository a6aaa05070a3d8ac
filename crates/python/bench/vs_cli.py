"""What a planner run costs from Python against the `omaco` command (docs/python.md).

    python crates/python/bench/vs_cli.py [path/to/release/omaco] [runs]

For each scenario, OMACO with its 15 ants x 200 iterations (3,000 constructions), seed 1:
the CLI timed as the whole `omaco solve --quiet --out FILE` process, Python as
`omaco.solve(...)` plus `Plan.save(FILE)` (the CLI writes its file too). Runs alternate
between the two; medians and minima are printed as a Markdown table. Both must be release builds
(the wheel from `pip install ./crates/python`, the CLI from `cargo build --release -p
omaco-cli`). Prints timings only; it asserts nothing about speed.
"""

import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import omaco

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ["paper-complete-10", "paper-incomplete-15"]


def main() -> None:
    cli = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "omaco")
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    out = pathlib.Path(tempfile.mkdtemp()) / "plan.json"
    print("| scenario | constructions | CLI median (min), s | Python median (min), s "
          "| Python / CLI, medians (mins) | CPU s, CLI / Python (medians) | same J |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | --- |")
    for name in SCENARIOS:
        sc = omaco.Scenario.builtin(name)
        cli_t, py_t, cli_cpu, py_cpu = [], [], [], []
        for _ in range(runs):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t = time.perf_counter()
            subprocess.run([cli, "solve", name, "--seed", "1", "--quiet", "--out", str(out)],
                           check=True, stdout=subprocess.DEVNULL)
            cli_t.append(time.perf_counter() - t)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cli_cpu.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
            cli_plan = omaco.Plan.load(out)
            t = time.perf_counter()
            c0 = time.process_time()
            plan = omaco.solve(sc, seed=1)
            plan.save(out)
            py_cpu.append(time.process_time() - c0)
            py_t.append(time.perf_counter() - t)
        c, p = statistics.median(cli_t), statistics.median(py_t)
        cm, pm = min(cli_t), min(py_t)
        same = plan.metrics["j"] == cli_plan.metrics["j"]
        print(f"| {name} | {plan.history['constructions']} | {c:.3f} ({cm:.3f}) | "
              f"{p:.3f} ({pm:.3f}) | {p / c:.2f} ({pm / cm:.2f}) | "
              f"{statistics.median(cli_cpu):.3f} / {statistics.median(py_cpu):.3f} | "
              f"{'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
