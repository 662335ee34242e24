"""Python against the CLI: the cost of importing mend and of one factory
recovery (the paper's Violation 1) through the package, beside the same
work done by the `mend` binary. A benchmark, not a test: run it on release
builds (`pip install ./python`, `cargo build --release -p mend-cli`):

    python python/bench.py --cli target/release/mend [--runs 30]

Each figure is the median of the runs, in milliseconds; processes are
started fresh every run, so caches are the operating system's only.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FACTORY = REPO / "examples/factory.toml"
VIOLATION = REPO / "tests/data/recover/factory_violation1.json"

IN_PROCESS = """
import json, sys, time
t0 = time.perf_counter()
import mend
t1 = time.perf_counter()
scenario = mend.Scenario.load(sys.argv[1])
spec = mend.Spec.load(sys.argv[2])
step = json.load(open(sys.argv[3]))
t2 = time.perf_counter()
r = mend.recover(spec, step, scenario=scenario)
t3 = time.perf_counter()
assert [s.name for s in r.new_skills] == ["place4"], r.new_skills
print(json.dumps({"import": (t1 - t0) * 1e3, "load": (t2 - t1) * 1e3, "recover": (t3 - t2) * 1e3,
                  "recover_total_ms": r.timings["total"]}))
"""


def wall(cmd):
    start = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True)
    took = (time.perf_counter() - start) * 1e3
    if out.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{out.stderr}")
    return took, out.stdout


def median(xs):
    return statistics.median(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default=str(REPO / "target/release/mend"))
    ap.add_argument("--runs", type=int, default=30)
    args = ap.parse_args()
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "factory.structuredslugsplus"
        wall([args.cli, "compile", FACTORY, "-o", spec])
        recover_cmd = [args.cli, "recover", spec, "--triplet", VIOLATION, "--scenario", FACTORY]
        rows = {k: [] for k in ("python", "import", "py_load", "py_recover", "py_stage_total",
                                "cli_start", "cli_recover", "python_process")}
        for _ in range(args.runs):
            took, out = wall([py, "-c", IN_PROCESS, FACTORY, spec, VIOLATION])
            inside = json.loads(out)
            rows["python_process"].append(took)
            rows["import"].append(inside["import"])
            rows["py_load"].append(inside["load"])
            rows["py_recover"].append(inside["recover"])
            rows["py_stage_total"].append(inside["recover_total_ms"])
            rows["python"].append(wall([py, "-c", "pass"])[0])
            rows["cli_start"].append(wall([args.cli, "--version"])[0])
            rows["cli_recover"].append(wall(recover_cmd)[0])
    m = {k: median(v) for k, v in rows.items()}
    py_work = m["import"] + m["py_load"] + m["py_recover"]
    cli_work = m["cli_recover"]
    print(f"median of {args.runs} runs, milliseconds")
    print(f"  python -c pass (the interpreter alone)         {m['python']:8.1f}")
    print(f"  import mend (in the process)                   {m['import']:8.1f}")
    print(f"  mend --version (the binary's start)            {m['cli_start']:8.1f}")
    print(f"  load scenario + spec + step (Python)           {m['py_load']:8.1f}")
    print(f"  mend.recover(...) (Python)                     {m['py_recover']:8.1f}  (its stages: {m['py_stage_total']:.1f})")
    print(f"  import + load + recover (Python)               {py_work:8.1f}")
    print(f"  mend recover ... (the CLI process, all of it)  {cli_work:8.1f}")
    print(f"  whole Python process                           {m['python_process']:8.1f}")
    print(f"  Python / CLI, the work: {py_work / cli_work:.2f}; "
          f"recover call / CLI process: {m['py_recover'] / cli_work:.2f}; "
          f"whole process / CLI: {m['python_process'] / cli_work:.2f}")


if __name__ == "__main__":
    main()
