"""Build step of the gcfseg Python package: builds libgcfseg with cargo and bundles it.

``pip install ./bindings/python`` (from the repository root) runs this under pip's build
isolation (setuptools and wheel come from PyPI). The shared library is

* the file named by ``GCFSEG_LIBRARY`` when that variable is set (a prebuilt library), or
* built here with ``cargo build --release -p gcfseg-capi --lib`` in the repository root, found relative to
  this file (``bindings/python/setup.py`` -> ``../..``), and located through cargo's JSON
  messages (so ``CARGO_TARGET_DIR`` and the like are honoured);

then copied into the package (``gcfseg/libgcfseg.so``). The wheel is tagged
``py3-none-<platform>``: it holds a native library but no CPython extension.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

try:  # setuptools >= 70.1 has bdist_wheel itself
    from setuptools.command.bdist_wheel import bdist_wheel as _bdist_wheel
except ImportError:  # older setuptools: the wheel package's
    from wheel.bdist_wheel import bdist_wheel as _bdist_wheel

HERE = Path(__file__).resolve().parent

if sys.platform == "darwin":
    LIBRARY_FILENAME = "libgcfseg.dylib"
elif sys.platform == "win32":
    LIBRARY_FILENAME = "gcfseg.dll"
else:
    LIBRARY_FILENAME = "libgcfseg.so"


def _repo_root():
    """The Cargo project this package belongs to, or None (e.g. when built from an sdist)."""
    root = HERE.parent.parent
    cargo_toml = root / "Cargo.toml"
    if cargo_toml.is_file() and re.search(r'(?m)^name\s*=\s*"gcfseg"', cargo_toml.read_text()):
        return root
    return None


def _version() -> str:
    root = _repo_root()
    if root is not None:
        text = (root / "Cargo.toml").read_text()
        package = text.split("[package]", 1)[-1].split("\n[", 1)[0]
        m = re.search(r'(?m)^version\s*=\s*"([^"]+)"', package)
        if m:
            return m.group(1)
    return os.environ.get("GCFSEG_VERSION", "0.0.0")


def _cargo() -> str:
    for candidate in (os.environ.get("CARGO"), shutil.which("cargo"),
                      str(Path.home() / ".cargo" / "bin" / "cargo")):
        if candidate and Path(candidate).is_file():
            return candidate
    raise SystemExit(
        "gcfseg: cargo not found (looked at $CARGO, PATH and ~/.cargo/bin/cargo). Install Rust "
        "(https://rustup.rs), or set GCFSEG_LIBRARY to a prebuilt " + LIBRARY_FILENAME)


def _build_library() -> Path:
    prebuilt = os.environ.get("GCFSEG_LIBRARY")
    if prebuilt:
        path = Path(prebuilt).resolve()
        if not path.is_file():
            raise SystemExit(f"gcfseg: GCFSEG_LIBRARY={prebuilt} is not a file")
        print(f"gcfseg: bundling the prebuilt library {path}", file=sys.stderr)
        return path
    root = _repo_root()
    if root is None:
        raise SystemExit(
            f"gcfseg: no Cargo.toml of gcfseg at {HERE.parent.parent} (this package must be "
            "built from bindings/python of the gcfseg repository), and GCFSEG_LIBRARY is not "
            f"set to a prebuilt {LIBRARY_FILENAME}")
    cmd = [_cargo(), "build", "--release", "-p", "gcfseg-capi", "--lib", "--message-format=json-render-diagnostics"]
    print(f"gcfseg: running {' '.join(cmd)} in {root}", file=sys.stderr, flush=True)
    proc = subprocess.run(cmd, cwd=root, stdout=subprocess.PIPE, text=True)
    found = []
    for line in proc.stdout.splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if msg.get("reason") == "compiler-message":
            print(msg.get("message", {}).get("rendered", ""), file=sys.stderr, end="")
        if (msg.get("reason") == "compiler-artifact"
                and msg.get("target", {}).get("name") == "gcfseg"
                and "cdylib" in msg.get("target", {}).get("kind", [])):
            found += [Path(f) for f in msg.get("filenames", [])
                      if Path(f).name == LIBRARY_FILENAME]
    if proc.returncode != 0:
        raise SystemExit(f"gcfseg: cargo build failed (exit code {proc.returncode})")
    if not found:
        raise SystemExit(f"gcfseg: cargo built no {LIBRARY_FILENAME} (is crate-type cdylib?)")
    return found[-1]


class BuildPyWithLibrary(build_py):
    """build_py, then the shared library into the built package."""

    def run(self):
        super().run()
        library = _build_library()
        if getattr(self, "editable_mode", False):
            # An editable install imports from src/; the package then finds the library in
            # the repository's target/ directory (see gcfseg/_library.py).
            return
        dest = Path(self.build_lib) / "gcfseg" / LIBRARY_FILENAME
        dest.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(library), str(dest), preserve_mode=True)

    def get_outputs(self, include_bytecode=1):
        outputs = super().get_outputs(include_bytecode)
        if not getattr(self, "editable_mode", False):
            outputs.append(str(Path(self.build_lib) / "gcfseg" / LIBRARY_FILENAME))
        return outputs


class BinaryDistribution(Distribution):
    """Holds a native library: install into platlib, platform wheel."""

    def has_ext_modules(self):
        return True


class BdistWheel(_bdist_wheel):
    def finalize_options(self):
        super().finalize_options()
        self.root_is_pure = False

    def get_tag(self):
        _python, _abi, platform = super().get_tag()
        return "py3", "none", platform


setup(
    version=_version(),
    distclass=BinaryDistribution,
    cmdclass={"build_py": BuildPyWithLibrary, "bdist_wheel": BdistWheel},
)
