"""The installed environment matches the lock: one OpenCV (headless), Python 3.11."""

from __future__ import annotations

import re
import sys
from importlib import metadata

import pytest

from cracklib.pipeline import paths

REQUIRED = [
    "jupyterlab", "papermill", "opencv-python-headless", "plantcv", "sknw", "networkx",
    "pywavelets", "scikit-learn", "scipy", "scikit-image", "matplotlib", "pandas",
    "pyarrow", "tqdm", "ipywidgets", "torch", "torchvision", "pybullet", "pytest", "hypothesis",
    "pytest-xdist",
]  # fmt: skip


def lock_pins() -> dict[str, str]:
    text = (paths.ROOT / "environment.lock").read_text()
    return {m[1].lower(): m[2] for m in re.finditer(r"^([A-Za-z0-9_.\-]+)==(\S+)", text, re.M)}


def test_python_is_311():
    assert sys.version_info[:2] == (3, 11)


def test_gui_opencv_is_not_installed():
    """plantcv asks for opencv-python; two cv2 wheels in one folder break each other."""
    with pytest.raises(metadata.PackageNotFoundError):
        metadata.version("opencv-python")
    assert metadata.version("opencv-python-headless")


def test_cv2_is_the_headless_build():
    import cv2

    assert cv2.__version__ == metadata.version("opencv-python-headless").rsplit(".", 1)[0]
    gui = re.search(r"GUI:\s*(\S+)", cv2.getBuildInformation())
    assert gui is not None and gui[1].upper() == "NONE"


def test_lock_pins_every_required_package_with_hashes():
    pins = lock_pins()
    for name in REQUIRED:
        assert name in pins, f"{name} missing from environment.lock"
    assert "opencv-python" not in pins
    text = (paths.ROOT / "environment.lock").read_text()
    blocks = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 1)[1])
    for block in blocks:
        if "==" in block.split("\n", 1)[0]:
            assert "--hash=sha256:" in block, block.split("\n", 1)[0]
    assert pins["torch"] == "2.14.1" and pins["torchvision"] == "0.29.1"


@pytest.mark.parametrize("name", REQUIRED)
def test_installed_versions_match_the_lock(name):
    assert metadata.version(name) == lock_pins()[name]


def test_importing_cracklib_is_cheap():
    import subprocess

    code = (
        "import sys, cracklib, cracklib.vision, cracklib.planning, cracklib.tactile, "
        "cracklib.metrics, cracklib.types, cracklib.check, cracklib.pipeline.io; "
        "heavy = {'torch', 'cv2', 'plantcv', 'matplotlib', 'pybullet'} & set(sys.modules); "
        "print(sorted(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def _finder(tmp_path, tools: dict[str, str]):
    """Run tools/find-python311.sh with only ``tools`` (name -> sh script) on PATH."""
    import os
    import shutil
    import subprocess

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    os.symlink(shutil.which("cat"), bin_dir / "cat")
    for name, body in tools.items():
        (bin_dir / name).write_text("#!/bin/sh\n" + body + "\n")
        (bin_dir / name).chmod(0o755)
    return subprocess.run(
        ["/bin/sh", str(paths.ROOT / "tools" / "find-python311.sh")],
        env={"PATH": str(bin_dir), "HOME": str(tmp_path)},
        capture_output=True, text=True, check=False,
    )  # fmt: skip


def test_without_python_311_make_says_what_to_install(tmp_path):
    """A current Ubuntu: python3 is 3.12, no uv, no pyenv."""
    out = _finder(tmp_path, {"python3": "exit 1"})  # the version check fails: not 3.11
    assert out.returncode == 1 and out.stdout == ""
    assert "No Python 3.11 found" in out.stderr
    for hint in ("uv python install 3.11", "apt install python3.11 python3.11-venv",
                 "pyenv install 3.11", "PYTHON=/path/to/python3.11"):  # fmt: skip
        assert hint in out.stderr


def test_with_uv_make_installs_python_311(tmp_path):
    py = tmp_path / "py311"
    uv = (f'if [ "$2" = install ]; then : > {tmp_path}/installed; exit 0; fi\n'
          f'[ -f {tmp_path}/installed ] && echo {py}')  # fmt: skip
    py.write_text("#!/bin/sh\nexit 0\n")  # a 3.11: the version check passes
    py.chmod(0o755)
    out = _finder(tmp_path, {"python3": "exit 1", "uv": uv})
    assert out.returncode == 0 and out.stdout.strip() == str(py)
    assert "installing one with uv" in out.stderr and (tmp_path / "installed").is_file()


def test_one_project_version():
    """The version in a batch point's identity: package, pyproject and changelog agree."""
    import tomllib

    import cracklib

    project = tomllib.loads((paths.ROOT / "pyproject.toml").read_text())["project"]["version"]
    newest = re.search(r"^## (\S+)", (paths.ROOT / "CHANGELOG.md").read_text(), re.M)[1]
    assert cracklib.__version__ == project == newest
