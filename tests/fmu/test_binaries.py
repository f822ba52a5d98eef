"""Both FMUs (and ForceSignal) carry Linux and Windows x86_64 binaries: the Windows DLLs,
cross-built with Debian's mingw-w64, export exactly the FMI functions the Linux libraries export and need
only Windows system DLLs; the Linux libraries need no glibc symbol version above 2.17, and their floor is the one the documentation
states."""
import re
import shutil
import subprocess
import zipfile

import pytest

from fmu import harness as H
from fmu import variables

pytestmark = pytest.mark.fmu
FMUS = {"OrigamiBurrower.fmu": ("linux64", "win64", "OrigamiBurrower", 2),
        "OrigamiBurrower_fmi3.fmu": ("x86_64-linux", "x86_64-windows", "OrigamiBurrower", 3),
        "ForceSignal.fmu": ("linux64", "win64", "ForceSignal", 2)}
OBJDUMP_WIN = "x86_64-w64-mingw32-objdump"     # binutils-mingw-w64-x86-64 (tools/setup-apt.sh)


def extract(fmu, member, tmp_path):
    out = tmp_path / member.replace("/", "_")
    with zipfile.ZipFile(H.BUILD / fmu) as z:
        out.write_bytes(z.read(member))
    return out


def linux_exports(so):
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    return {m for m in re.findall(r" T (\S+)", out)}


def windows_exports_and_imports(dll):
    tool = shutil.which(OBJDUMP_WIN)
    assert tool, f"{OBJDUMP_WIN} is missing: run tools/setup-apt.sh (binutils-mingw-w64-x86-64)"
    out = subprocess.run([tool, "-p", str(dll)], capture_output=True, text=True, check=True).stdout
    table = out.split("[Ordinal/Name Pointer] Table", 1)[1]
    exports = set(re.findall(r"^\s*\[\s*\d+\]\s+(\S+)\s*$", table, re.M))
    imports = set(re.findall(r"DLL Name: (\S+)", out))
    assert "file format pei-x86-64" in out
    return exports, imports


@pytest.mark.parametrize("fmu", list(FMUS))
def test_windows_dll_exports_the_fmi_functions(fmu, tmp_path):
    linux, windows, name, version = FMUS[fmu]
    with zipfile.ZipFile(H.BUILD / fmu) as z:
        names = set(z.namelist())
    assert f"binaries/{linux}/{name}.so" in names and f"binaries/{windows}/{name}.dll" in names
    so_syms = linux_exports(extract(fmu, f"binaries/{linux}/{name}.so", tmp_path))
    dll_syms, imports = windows_exports_and_imports(extract(fmu, f"binaries/{windows}/{name}.dll", tmp_path))
    assert dll_syms == so_syms                               # the same API, nothing internal exported
    assert all(s.startswith(f"fmi{version}") for s in dll_syms) and len(dll_syms) >= 30
    for f in ("DoStep", "Instantiate" if version == 2 else "InstantiateCoSimulation", "GetVersion"):
        assert f"fmi{version}{f}" in dll_syms
    assert imports <= {"KERNEL32.dll", "msvcrt.dll"}, imports  # no libgcc / mingw runtime DLL needed


def glibc_needs(so) -> dict:
    """{symbol: its GLIBC_x.y version as a tuple} of a library's undefined dynamic symbols (objdump -T)."""
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    return {sym: tuple(int(x) for x in v.split(".")) for v, sym in re.findall(r"\(GLIBC_(\d+(?:\.\d+)+)\)\s+(\S+)", out)}


@pytest.mark.parametrize("fmu", list(FMUS))
def test_linux_glibc_floor_is_the_documented_one(fmu, tmp_path):
    """No symbol version above GLIBC_2.17 (objdump -T of the Linux library in the archive): it loads on glibc 2.17
    (CentOS 7) and later; exp and log are bound to GLIBC_2.2.5; the newest need is variables.GLIBC_FLOOR, as the
    documentation page says."""
    linux, _, name, _ = FMUS[fmu]
    needs = glibc_needs(extract(fmu, f"binaries/{linux}/{name}.so", tmp_path))
    promised = tuple(map(int, variables.GLIBC_PROMISED.split(".")))
    assert needs and max(needs.values()) <= promised, {s: v for s, v in needs.items() if v > promised}
    floor = tuple(map(int, variables.GLIBC_FLOOR.split(".")))
    if name == "OrigamiBurrower":
        assert max(needs.values()) == floor
        assert {s for s, v in needs.items() if v == floor} == set(variables.GLIBC_FLOOR_SYMBOLS)
        assert needs["exp"] == needs["log"] == (2, 2, 5)
    else:
        assert max(needs.values()) <= floor
    with zipfile.ZipFile(H.FMU_PATHS[2]) as z:
        page = z.read("documentation/index.html").decode()
    assert f"glibc {variables.GLIBC_FLOOR}" in page and f"glibc {variables.GLIBC_PROMISED}" in page
