"""The built wheel carries the kernels and works from any folder (non-editable install)."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_wheel_ships_kernels_and_runs_outside_the_source_tree(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
                   check=True)
    (wheel,) = wheels.glob("pyperlin_cl-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    kernel_files = sorted(path.name for path in (ROOT / "kernels").glob("*.cl"))
    assert "noise.cl" in kernel_files
    assert [name for name in kernel_files if f"pyperlin_cl/kernels/{name}" not in names] == []

    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
                   check=True)
    script = (
        "import json, pyperlin_cl as pn\n"
        "from pyperlin_cl.engine.program import kernel_source_dir\n"
        "v = pn.Noise('improved').grid((4, 4, 4), step=0.3)\n"
        "print(json.dumps({'module': pn.__file__, 'kernels': str(kernel_source_dir()), 'shape': v.shape}))\n"
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))
    result = subprocess.run([sys.executable, "-c", script], cwd=elsewhere, env=env, check=True,
                            capture_output=True, text=True)
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["module"].startswith(str(site))
    assert report["kernels"].startswith(str(site))
    assert report["shape"] == [4, 4, 4]
