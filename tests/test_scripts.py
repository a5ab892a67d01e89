"""The Python API from a plain script, as users paste it: no ``if __name__ == "__main__":``
guard.  The process pool spawns its workers without running the script again in each
(``runner._callers_script_hidden``): before, every worker re-ran the sweep, the pool broke with
76 lines of traceback and left a file that every rerun refused."""

import subprocess
import sys
import textwrap

import numpy as np
from conftest import assert_same_h5

import cfdyn

SCRIPT = textwrap.dedent("""
    import numpy as np, cfdyn
    m = cfdyn.model("sdof", zeta=0.05)
    s = cfdyn.sweep(m, "omega_h", np.linspace(0.5, 0.9, 6), out="s.h5", workers=2,
                    transient=20, record=4)
    print(s.counts()["done"])
""")


def test_a_sweep_from_a_script_without_a_main_guard_runs_once(tmp_path):
    (tmp_path / "snippet.py").write_text(SCRIPT)
    res = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr[-3000:]
    assert res.stdout.split() == ["12"], res.stdout  # 6 values, up and down, printed once
    # the same campaign as the sweep made in this process (a notebook), bit for bit
    ref = tmp_path / "ref.h5"
    cfdyn.sweep(cfdyn.model("sdof", zeta=0.05), "omega_h", np.linspace(0.5, 0.9, 6), out=ref,
                workers=1, transient=20, record=4)
    # provenance of when and from where: the script imports the installed cfdyn, this
    # process may import the source tree (another git_commit)
    assert_same_h5(ref, tmp_path / "s.h5", ignore=("created_utc", "checkpoint_utc",
                                                   "command_line", "git_commit"))


def test_version_prints_one_line():
    """Before: an ImportError traceback (``__version__`` imported from the wrong package)."""
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "--version"], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0 and res.stderr == "", res.stderr
    assert res.stdout.strip() == f"cfdyn {cfdyn.__version__}"
