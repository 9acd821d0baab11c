"""Nengo 4.1's own test suite against pyhexapod.nengo.Simulator.

Full run (make nengo-suite): the suite with our simulator, then with the
reference simulator (as ``nengo.simulator.Simulator``, so Nengo's plugin
selects the same tests, and without the unsupported list); prints both
pass counts and the share of the reference's passing tests that pass on
ours too, and exits non-zero below 90 %. Smoke run (make nengo-smoke, part
of make test): only the tests listed in smoke.txt, ours only, exits with
pytest's status.

    python tests/nengo/run_suite.py [--smoke] [--out DIR] [-- extra pytest args]
"""

import argparse
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
TARGET_SHARE = 0.90


def results(xml_path):
    """{test id: "passed" | "failed" | "skipped"} from a JUnit XML report."""
    out = {}
    for case in ET.parse(xml_path).getroot().iter("testcase"):
        key = f"{case.get('classname')}::{case.get('name')}"
        kinds = {child.tag for child in case}
        if kinds & {"failure", "error"}:
            out[key] = "failed"
        elif "skipped" in kinds:
            out[key] = "skipped"
        else:
            out[key] = "passed"
    return out


def command(targets, xml_path, reference, extra):
    cmd = [sys.executable, "-m", "pytest", *targets, "-c", str(HERE / "pytest.ini"),
           "-p", "no:cacheprovider", "-q", "-rfE", "--junitxml", str(xml_path)]
    if reference:
        cmd += ["-o", "nengo_simulator=nengo.simulator.Simulator", "-o", "nengo_test_unsupported="]
    return cmd + extra


def run(targets, xml_path, reference, extra):
    cmd = command(targets, xml_path, reference, extra)
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, cwd=HERE).returncode


def counts(res):
    return {k: sum(1 for v in res.values() if v == k) for k in ("passed", "failed", "skipped")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="only the tests in smoke.txt, ours only")
    ap.add_argument("--out", type=Path, default=Path("out/nengo-suite"))
    ap.add_argument("extra", nargs="*", help="extra pytest arguments (after --)")
    args = ap.parse_args()
    args.out = args.out.resolve()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.smoke:
        lines = [ln.strip() for ln in (HERE / "smoke.txt").read_text().splitlines()]
        tests = [ln.split("::") for ln in lines if ln and not ln.startswith("#")]
        # Whole modules by import name, narrowed by -k to the listed test
        # names (pytest 7 does not find `file::test` ids under site-packages).
        modules = sorted({path[: -len(".py")].replace("/", ".") for path, _ in tests})
        names = " or ".join(sorted({name for _, name in tests}))
        targets = ["--pyargs", *modules, "-k", names]
        rc = run(targets, args.out / "smoke.xml", False, args.extra)
        print("pyhexapod smoke:", counts(results(args.out / "smoke.xml")))
        return rc
    # Both suites at once (one process each, so two cores are used), their
    # output in log files beside the reports.
    procs = []
    for name, reference in (("pyhexapod", False), ("reference", True)):
        cmd = command(["--pyargs", "nengo"], args.out / f"{name}.xml", reference, args.extra)
        log = open(args.out / f"{name}.log", "w")
        print("+", " ".join(cmd), ">", log.name, flush=True)
        procs.append((subprocess.Popen(cmd, cwd=HERE, stdout=log, stderr=subprocess.STDOUT), log))
    for proc, log in procs:
        proc.wait()
        log.close()
    ours, ref = results(args.out / "pyhexapod.xml"), results(args.out / "reference.xml")
    ref_pass = {k for k, v in ref.items() if v == "passed"}
    both = {k for k in ref_pass if ours.get(k) == "passed"}
    share = len(both) / max(len(ref_pass), 1)
    print(f"reference simulator: {counts(ref)}")
    print(f"pyhexapod.nengo:     {counts(ours)}")
    print(f"of the {len(ref_pass)} tests the reference passes, pyhexapod passes {len(both)} "
          f"({100 * share:.1f} %, target {100 * TARGET_SHARE:.0f} %)")
    lost = sorted(ref_pass - both)
    (args.out / "lost.txt").write_text("".join(f"{k}\t{ours.get(k, 'missing')}\n" for k in lost))
    print(f"the others ({len(lost)}, with our outcome): {args.out / 'lost.txt'}")
    return 0 if share >= TARGET_SHARE else 1


if __name__ == "__main__":
    sys.exit(main())
