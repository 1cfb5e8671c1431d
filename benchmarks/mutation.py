"""Mutation check of the friction laws and the injection: does the test suite notice a wrong formula?

Each mutant changes one operator or constant of ``src/mjfriction/friction/`` or ``injection/dispatch.py`` (a
copy of the tree in a temporary folder, never the checkout); the fast tests of the laws and the
injection run on it, and the mutant is *killed* when at least one of them fails. The report is the
fraction killed, and the survivors with their change (each survivor is a formula no test pins down).

    python benchmarks/mutation.py            # ~15 s per mutant on 2 cores
    python benchmarks/mutation.py --list     # the mutants only

mutmut and cosmic-ray would do the same with generated mutants; this list is written by hand so that
every mutant is a plausible slip (a sign, a missing term, a swapped branch), not noise.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# test_engine_plugin.py holds the plugin's every law to its Python law bit for bit, and test_paths.py whole runs of
# the two paths: the runs step the plugin, so a slip in a Python law (the readable reference) is caught there,
# or by nothing that runs a scenario.
TESTS = [
    "tests/unit/test_laws.py",
    "tests/plants/test_injection.py",
    "tests/plants/test_coupled_stick.py",
    "tests/plants/test_arm2.py",
    "tests/plants/test_wagon_closed_form.py",
    "tests/papers/test_p4_native.py",
    "tests/plants/test_engine_plugin.py",
    "tests/plants/test_paths.py",
]

# (file, exact text, replacement, what the slip is)
MUTANTS = [
    ("friction/lugre.py", "self.sigma0 * z + self.sigma1 * (z_new - z) / h",
     "self.sigma0 * z - self.sigma1 * (z_new - z) / h", "LuGre: sigma1 of the wrong sign"),
    ("friction/lugre.py", "self.sigma0 * z + self.sigma1 * (z_new - z) / h + self.sigma2 * v",
     "self.sigma0 * z + self.sigma2 * v", "LuGre: bristle damping left out"),
    ("friction/lugre.py", "+ self.sigma2 * v, (z_new,)", "- self.sigma2 * v, (z_new,)",
     "LuGre: viscous term of the wrong sign"),
    ("friction/lugre.py", "self.fc + (self.fs - self.fc) * math.exp(-((v / self.vs) ** 2))",
     "self.fs + (self.fs - self.fc) * math.exp(-((v / self.vs) ** 2))", "LuGre: Stribeck curve from fs"),
    ("friction/classical.py", "return self.fk_pos + self.viscous_pos * v", "return self.fs_pos + self.viscous_pos * v",
     "Classical: slides at the static level"),
    ("friction/classical.py", "return self.fs_pos if s > 0 else self.fs_neg",
     "return self.fs_neg if s > 0 else self.fs_pos", "Classical: breakaway levels swapped"),
    ("friction/stick.py", "if s != 0.0 and abs(f) > law.hold_limit(s):",
     "if s != 0.0 and abs(f) > 1.5 * law.hold_limit(s):", "stick (one joint): holds 50 % above the static level"),
    ("friction/stick.py", "f = (v / h + a) / w\n        s = sgn(f)", "f = a / w\n        s = sgn(f)",
     "stick (one joint): residual velocity not cancelled (creep)"),
    ("friction/stick.py", "if (v + h * (a - w * f)) * sgn(v) <= 0.0:", "if (v + h * (a - w * f)) * sgn(v) < -1.0:",
     "stick (one joint): a sliding joint is never caught"),
    ("friction/stick.py", "sol = np.linalg.solve(np.array([[W[i][j] for j in stuck] for i in stuck]), rhs)",
     "sol = rhs / np.array([W[i][i] for i in stuck])", "stick (coupled): diagonal of M^-1 only"),
    ("friction/stick.py", "if worst < 0 or ratio > worst_ratio:", "if worst < 0 or ratio < worst_ratio:",
     "stick (coupled): releases the least violating joint first"),
    ("friction/stick.py", "            others += row[k] * fl\n", "            others += 0.0 * row[k] * fl\n",
     "stick (coupled): the other joints' friction left out"),
    ("injection/dispatch.py", "tau = v.passive + v.applied - v.bias", "tau = v.passive + v.applied + v.bias",
     "injection: bias force of the wrong sign"),
    ("injection/dispatch.py",
     "            tau[d.moment_colind[adr:adr + nnz]] += d.actuator_moment[adr:adr + nnz] * v.force[a]\n",
     "            pass\n", "injection: tendon drives left out"),
    ("injection/dispatch.py", "return -entry.forces[entry.slot[i]]", "return entry.forces[entry.slot[i]]",
     "injection: friction applied along the motion"),
    ("friction/dahl.py", "return f, (dahl_relax(f, v, h, self.sigma, self.fc, self.exponent),)",
     "return f, (dahl_relax(f, -v, h, self.sigma, self.fc, self.exponent),)", "Dahl: state driven by -v"),
    ("friction/karnopp.py", "return s * self.fs, ()", "return s * self.fc, ()",
     "Karnopp: breaks away at the Coulomb level"),
]


def run(mutants) -> list[tuple[str, bool, float]]:
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        shutil.copytree(ROOT, tree, ignore=shutil.ignore_patterns(".git", ".venv", "runs", "__pycache__", "docs"))
        pkg = tree / "src" / "mjfriction"
        # the fast tier only (pytest -m "not slow"): the everyday command must kill every mutant
        cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-m", "not slow", *TESTS]
        env = {"PYTHONPATH": str(tree / "src"), "PATH": "/usr/bin:/bin", "HOME": tmp}
        base = subprocess.run(cmd, cwd=tree, capture_output=True, text=True, env=env)
        if base.returncode != 0:  # the tests must pass on the unmutated copy, or a "kill" means nothing
            raise SystemExit("the tests fail on the unmutated tree:\n" + base.stdout[-2000:])
        print("unmutated tree: tests pass", flush=True)
        for rel, old, new, what in mutants:
            f = pkg / rel
            text = f.read_text()
            if text.count(old) != 1:
                raise SystemExit(f"mutant {what!r}: the text to change occurs {text.count(old)} times in {rel}")
            f.write_text(text.replace(old, new))
            t0 = time.perf_counter()
            r = subprocess.run(cmd, cwd=tree, capture_output=True, text=True, env=env)
            f.write_text(text)
            out.append((what, r.returncode != 0, time.perf_counter() - t0))
            print(f"{'killed  ' if r.returncode else 'SURVIVED'} {what} ({out[-1][2]:.0f} s)", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    args = ap.parse_args()
    if args.list:
        for rel, _old, _new, what in MUTANTS:
            print(f"{rel:24s} {what}")
        return
    res = run(MUTANTS)
    killed = sum(k for _, k, _ in res)
    print(f"\n{killed} of {len(res)} mutants killed ({100 * killed / len(res):.0f} %)")
    for what, k, _ in res:
        if not k:
            print(f"  survived: {what}")


if __name__ == "__main__":
    main()
