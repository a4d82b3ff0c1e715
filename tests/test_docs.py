"""Every example in the docs runs: the ``>>>`` blocks of docs/*.md and README.md,
and the docstring examples of every exactquads module, one test per file or module."""

from __future__ import annotations

import doctest
import importlib
import os
import pkgutil
from pathlib import Path

import pytest

import exactquads

ROOT = Path(__file__).resolve().parent.parent
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
PAGES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
MODULES = sorted(
    name
    for _, name, _ in pkgutil.walk_packages(exactquads.__path__, prefix="exactquads.")
    if not name.endswith("__main__")  # running it would start the CLI
)


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_markdown_examples(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # an example that writes a relative path writes here
    failures, tried = doctest.testfile(
        str(page), module_relative=False, optionflags=FLAGS, encoding="utf-8", verbose=False
    )
    where = page.relative_to(ROOT)
    assert failures == 0, f"{failures} of {tried} examples failed in {where} (output above)"


def test_the_python_pages_have_examples() -> None:
    # the pages that promise runnable Python examples must have some
    for name in ("tutorial.md", "why-exact.md", "gallery.md", "api.md"):
        text = (ROOT / "docs" / name).read_text(encoding="utf-8")
        assert ">>> " in text, name
    assert ">>> " in (ROOT / "README.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", MODULES)
def test_module_docstring_examples(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=FLAGS, verbose=False)
    tried = 0
    for test in finder.find(module):  # each with a copy of the module's globals
        result = runner.run(test)
        tried += result.attempted
    failures = runner.failures
    assert failures == 0, f"{failures} of {tried} docstring examples failed in {name}"


def test_docs_folder_is_small() -> None:
    images = ROOT / "docs" / "images"
    sizes = {p.name: p.stat().st_size for p in images.glob("*.png")} if images.is_dir() else {}
    assert all(size < 160_000 for size in sizes.values()), sizes
    assert sum(sizes.values()) < 2_000_000
    assert os.path.isfile(ROOT / "docs" / "make_images.py")
