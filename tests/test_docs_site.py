"""The documentation site (mkdocs.yml: docs/*.md and the API reference that mkdocstrings builds
from the docstrings) builds with ``mkdocs build --strict``, i.e. without a single warning: no
broken link or anchor, no page left out of the nav, no docstring that documents a parameter
its function does not have.  And the reference documents every public name: a name added to
``cfdyn.__all__`` and left out of docs/reference/api.md fails here."""

import dataclasses
import html
import importlib
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import cfdyn

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ("api", "results", "campaigns", "analyses", "models")
# the result objects of docs/reference/results.md
RESULTS = {"Record": "cfdyn.response.Record", "System": "cfdyn.models.base.System",
           "Orbit": "cfdyn.orbits.shooting.Orbit", "Branch": "cfdyn.orbits.branch.Branch",
           "SpecialPoint": "cfdyn.orbits.branch.SpecialPoint",
           "Campaign": "cfdyn.campaign.Campaign"}


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                          "--config-file", str(ROOT / "mkdocs.yml"), "--site-dir", str(out)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    log = res.stdout + res.stderr
    assert res.returncode == 0, f"mkdocs build --strict failed:\n{log[-4000:]}"
    assert "WARNING" not in log, log[-4000:]
    print(f"site built in {time.perf_counter() - t0:.1f} s")
    return out


def _page(site, name: str) -> str:
    path = site / "reference" / name / "index.html"
    assert path.exists(), f"the reference page {name} was not built"
    return path.read_text(encoding="utf-8")


def _ids(text: str) -> set[str]:
    return set(re.findall(r'\bid="([^"]+)"', text))


def _canonical(name: str) -> str:
    """Where the public ``name`` is defined (the anchor mkdocstrings gives it)."""
    if name == "__version__":
        return "cfdyn.__version__"
    obj = getattr(cfdyn, name)
    if callable(obj) and hasattr(obj, "__qualname__"):
        return f"{obj.__module__}.{obj.__qualname__}"
    return f"cfdyn.{cfdyn._PUBLIC[name]}.{name}"  # a value (the registry)


def test_the_site_builds_strictly_with_every_page(site):
    for page in ("model", "analysis", "orbits", "campaigns", "accuracy", "performance", "api"):
        assert (site / page / "index.html").exists(), f"docs/{page}.md is not in the site"
    assert (site / "index.html").exists()
    for name in REFERENCE:
        text = _page(site, name)
        assert 'class="doc doc-heading"' in text, f"reference/{name}: no object documented"


def test_every_public_name_is_in_the_api_reference(site):
    api = _page(site, "api")
    every = set().union(*(_ids(_page(site, n)) for n in REFERENCE))
    missing = []
    for name in cfdyn.__all__:
        path = _canonical(name)
        documented = path in every
        on_api_page = path in _ids(api) or f'#{path}"' in api  # documented there or linked
        if not (documented and on_api_page):
            missing.append(f"{name} ({path})")
    assert not missing, ("public names missing from the API reference (docs/reference/api.md): "
                         + ", ".join(missing))


def test_the_result_objects_and_their_fields_are_in_the_reference(site):
    text = _page(site, "results")
    ids = _ids(text)
    starts = {cls: text.find(f'id="{path}"') for cls, path in RESULTS.items()}
    for cls, path in RESULTS.items():
        assert path in ids, f"{cls} ({path}) is not on the results page"
    order = [*sorted(starts.values()), len(text)]
    for cls, path in RESULTS.items():
        i = starts[cls]
        section = html.unescape(text[i:order[order.index(i) + 1]])
        module, _, attr = path.rpartition(".")
        obj = getattr(importlib.import_module(module), attr)
        undocumented = [f.name for f in dataclasses.fields(obj)
                        if f"<code>{f.name}</code>" not in section]
        assert not undocumented, f"{cls}: fields without a line in the reference: {undocumented}"
