"""Runtimes from Python packages made visible to pyopencl's ICD loader (pyperlin_cl.engine.runtimes).

The registration is checked on made-up folders (what it adds to ``OCL_ICD_FILENAMES``, and why it
skips a runtime), and, in fresh interpreters, against the real loader: with Intel's CPU runtime
installed (the ``intel-cpu`` extra) its platform is listed beside PoCL's, and not when the
process listed the platforms before pyperlin-cl could register it; without it, ``pyperlin-cl
devices`` says it is not installed.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pyopencl as cl
import pytest

from pyperlin_cl.engine import runtimes
from pyperlin_cl.engine.device import shares_host_memory
from pyperlin_cl.engine.runtimes import INTEL_CPU, ICD_FILENAMES, SWITCH

from cli_process import run


def fake_install(folder: Path, skip: tuple[str, ...] = ()) -> Path:
    """A ``lib`` folder holding Intel's library and those it needs (empty files), less ``skip``."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in (INTEL_CPU.library, *(name for name, _ in INTEL_CPU.needs)):
        if name not in skip:
            (folder / name).write_bytes(b"")
    return folder / INTEL_CPU.library


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """Intel's runtime 'installed' in a made-up prefix, the only folder looked in."""
    lib = tmp_path / "prefix" / "lib"
    monkeypatch.setattr(runtimes, "library_folders", lambda: [lib])
    return lib


def registered(environ) -> list[runtimes.Registration]:
    return runtimes.register_into(environ)


def test_an_installed_runtime_is_appended_to_the_loaders_list(installed, tmp_path):
    library = fake_install(installed)
    environ = {"OCL_ICD_VENDORS": str(tmp_path / "no-vendors")}
    (done,) = registered(environ)
    assert done.registered and done.path == str(library)
    assert environ[ICD_FILENAMES] == str(library)
    # what the user listed stays, first
    environ = {ICD_FILENAMES: "/opt/other/libOther.so", "OCL_ICD_VENDORS": str(tmp_path / "no-vendors")}
    registered(environ)
    assert environ[ICD_FILENAMES] == f"/opt/other/libOther.so:{library}"


def test_a_runtime_not_installed_is_skipped_with_the_command_that_installs_it(installed):
    environ = {}
    (done,) = registered(environ)
    assert not done.registered and done.path is None
    assert "not installed" in done.reason and "pyperlin-cl[intel-cpu]" in done.reason
    assert ICD_FILENAMES not in environ


def test_missing_libraries_name_the_package_that_brings_them(installed, tmp_path):
    fake_install(installed, skip=("libimf.so", "libsvml.so"))
    environ = {"OCL_ICD_VENDORS": str(tmp_path / "no-vendors")}
    (done,) = registered(environ)
    assert not done.registered and ICD_FILENAMES not in environ
    assert "intel-cmplr-lib-rt" in done.reason and done.reason.count("intel-cmplr-lib-rt") == 1


def test_a_runtime_the_loader_finds_already_is_not_listed_twice(installed, tmp_path):
    library = fake_install(installed)
    vendors = tmp_path / "vendors"
    vendors.mkdir()
    (vendors / "intel64.icd").write_text("/opt/intel/oneapi/lib/libintelocl.so\n")
    environ = {"OCL_ICD_VENDORS": str(vendors)}
    (done,) = registered(environ)
    assert not done.registered and "intel64.icd" in done.reason and ICD_FILENAMES not in environ
    environ = {ICD_FILENAMES: str(library), "OCL_ICD_VENDORS": str(tmp_path / "no-vendors")}
    (done,) = registered(environ)
    assert not done.registered and environ[ICD_FILENAMES] == str(library)


@pytest.mark.parametrize("value", ["0", "off", "No"])
def test_the_switch_turns_registration_off(installed, tmp_path, value):
    fake_install(installed)
    environ = {SWITCH: value, "OCL_ICD_VENDORS": str(tmp_path / "no-vendors")}
    (done,) = registered(environ)
    assert not done.registered and SWITCH in done.reason and ICD_FILENAMES not in environ


def test_library_folders_are_the_prefixes_lib_and_each_site_packages_parent(monkeypatch, tmp_path):
    site = tmp_path / "env" / "lib" / "python3.x" / "site-packages"
    monkeypatch.setattr(sys, "path", [str(site), "/somewhere/else"])
    monkeypatch.setattr(sys, "prefix", str(tmp_path / "env"))
    assert runtimes.library_folders() == [tmp_path / "env" / "lib"]


LISTED = """
import pyopencl as cl
{before}
from pyperlin_cl.engine import device
print(sorted({{d.platform.name.strip() for d in device.all_devices()}}))
"""


def fresh_environment() -> dict[str, str]:
    """This process's environment less what its own registration added (children inherit it)."""
    environ = dict(os.environ)
    added = {r.path for r in runtimes.registrations() if r.registered}
    kept = [entry for entry in environ.pop(ICD_FILENAMES, "").split(":") if entry and entry not in added]
    if kept:
        environ[ICD_FILENAMES] = ":".join(kept)
    return environ


def platforms_in_a_fresh_process(before: str = "") -> str:
    done = subprocess.run([sys.executable, "-c", LISTED.format(before=before)], capture_output=True, text=True,
                          timeout=120, env=fresh_environment())
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_real_loader_lists_the_installed_runtime_or_devices_says_it_is_missing():
    library = runtimes.find_library(INTEL_CPU)
    lines = run("devices", env=fresh_environment()).stdout.splitlines()
    (line,) = [line for line in lines if line.startswith(f"runtime: {INTEL_CPU.title}")]
    if library is None:
        assert "skipped, not installed" in line
        return
    assert "listed above" in line or "finds it already" in line, line
    assert any(line.lstrip("* ").startswith("Intel(R) OpenCL / ") for line in lines)
    assert "Intel(R) OpenCL" in platforms_in_a_fresh_process()
    # the loader reads its list once, at the first platform query: too late after one
    if "listed above" in line:
        assert "Intel(R) OpenCL" not in platforms_in_a_fresh_process("cl.get_platforms()")


def test_cpu_devices_in_host_memory_write_in_place_and_simulators_do_not(queue):
    from pyperlin_cl.engine.device import all_devices, is_simulator

    cpu = bool(queue.device.type & cl.device_type.CPU) and not is_simulator(queue.device)
    assert shares_host_memory(queue.device) == cpu  # PoCL's and Intel's CPU devices report unified memory
    assert not any(shares_host_memory(d) for d in all_devices() if is_simulator(d))


def test_intel_names_intels_platform_never_a_device_named_for_an_intel_cpu():
    from pyperlin_cl.engine.device import all_devices, find_device

    intel = [d for d in all_devices() if "intel(r) opencl" in d.platform.name.lower()]
    if not intel:
        with pytest.raises(ValueError, match="matches no OpenCL device"):
            find_device("intel")
        return
    assert find_device("intel").int_ptr == intel[0].int_ptr
    assert find_device("pocl").platform.name.startswith("Portable Computing Language")


def test_the_default_and_cpu_prefer_pocl_to_another_cpu_runtime_listed_first(monkeypatch):
    from pyperlin_cl.engine import device as dev

    class Platform:
        def __init__(self, name):
            self.name = name

    class Device:
        def __init__(self, platform, kind=cl.device_type.CPU):
            self.platform, self.type, self.name = Platform(platform), kind, platform

    intel, pocl, gpu = Device("Intel(R) OpenCL"), Device("Portable Computing Language"), \
        Device("NVIDIA CUDA", cl.device_type.GPU)
    monkeypatch.setattr(dev, "all_devices", lambda: [Device("Oclgrind"), intel, pocl])
    assert dev.default_device()[0] is pocl and dev.find_device("cpu") is pocl
    assert dev.find_device("intel") is intel
    monkeypatch.setattr(dev, "all_devices", lambda: [intel, pocl, gpu])
    assert dev.default_device()[0] is gpu
    monkeypatch.setattr(dev, "all_devices", lambda: [Device("Oclgrind"), intel])
    assert dev.default_device() == (intel, "first CPU device (no GPU or PoCL)") and dev.find_device("cpu") is intel
