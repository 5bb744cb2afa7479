"""The installed package carries its own library, and says clearly when it cannot load one."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import gcfseg

from conftest import REPO_ROOT


def python(code: str, env_extra=None, cwd=None):
    env = {k: v for k, v in os.environ.items() if k != "GCFSEG_LIBRARY"}
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=60)


def test_the_installed_package_bundles_its_library():
    package = Path(gcfseg.__file__).resolve().parent
    assert "site-packages" in package.parts, f"tests must run on the installed package: {package}"
    assert Path(gcfseg.library_path).resolve() == package / gcfseg.LIBRARY_FILENAME
    assert (package / "py.typed").is_file()


def test_versions_agree_with_cargo_toml():
    text = (REPO_ROOT / "Cargo.toml").read_text()
    package = text.split("[package]", 1)[1].split("\n[", 1)[0]
    cargo_version = re.search(r'(?m)^version\s*=\s*"([^"]+)"', package).group(1)
    assert gcfseg.__version__ == gcfseg.library_version() == cargo_version


def test_no_environment_variable_needed(tmp_path):
    r = python("import gcfseg; print(gcfseg.library_path)", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == gcfseg.library_path


def test_gcfseg_library_overrides(tmp_path):
    copy = tmp_path / "libgcfseg.so"
    shutil.copy(gcfseg.library_path, copy)
    r = python("import gcfseg; print(gcfseg.library_path)", {"GCFSEG_LIBRARY": str(copy)})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(copy)


def test_a_missing_override_names_the_path():
    r = python("import gcfseg", {"GCFSEG_LIBRARY": "/nonexistent/libgcfseg.so"})
    assert r.returncode != 0
    assert "LibraryNotFoundError" in r.stderr
    assert "/nonexistent/libgcfseg.so: no such file" in r.stderr


def test_a_file_that_is_no_library_says_so(tmp_path):
    bogus = tmp_path / "libgcfseg.so"
    bogus.write_text("not an ELF file")
    r = python("import gcfseg", {"GCFSEG_LIBRARY": str(bogus)})
    assert r.returncode != 0
    assert f"{bogus}: cannot be loaded" in r.stderr


def test_a_package_without_its_library_lists_every_path_tried(tmp_path):
    package = Path(gcfseg.__file__).resolve().parent
    shutil.copytree(package, tmp_path / "gcfseg",
                    ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    code = ("import sys; sys.path.insert(0, sys.argv[1] if len(sys.argv) > 1 else '.'); "
            "import gcfseg")
    r = python(code, cwd=tmp_path)
    assert r.returncode != 0
    assert "cannot load the shared library libgcfseg.so" in r.stderr
    assert f"{tmp_path / 'gcfseg' / 'libgcfseg.so'}: no such file" in r.stderr
    assert "find_library('gcfseg')" in r.stderr
    assert "pip install ./bindings/python" in r.stderr
