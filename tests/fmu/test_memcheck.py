"""valgrind memcheck: no error and no leak for instantiate -> 1,000 steps -> get/set/serialize state ->
misuse -> free, in both FMUs' shared libraries loaded with dlopen (driver: fmu/tests/memcheck.c)."""
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
from fmu import harness as H

pytestmark = pytest.mark.fmu


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    import fmpy
    exe = tmp_path_factory.mktemp("memcheck") / "memcheck"
    inc = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["gcc", "-std=c99", "-g", "-O1", "-Wall", "-Wextra", "-Werror", "-I", str(inc),
                    str(ROOT / "fmu" / "tests" / "memcheck.c"), "-o", str(exe), "-ldl"], check=True)
    return exe


@pytest.mark.parametrize("version", [2, 3])
def test_valgrind_memcheck_no_error_no_leak(version, driver, tmp_path):
    valgrind = shutil.which("valgrind")
    assert valgrind, "valgrind is not installed: run `make setup` (tools/setup-apt.sh installs it)"
    plat = "linux64" if version == 2 else "x86_64-linux"
    with zipfile.ZipFile(H.FMU_PATHS[version]) as z:       # the library exactly as shipped in the FMU
        z.extract(f"binaries/{plat}/OrigamiBurrower.so", tmp_path)
    lib = tmp_path / "binaries" / plat / "OrigamiBurrower.so"
    _, md = H.unzipped(version)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    guid = md.guid if version == 2 else md.instantiationToken
    p = subprocess.run([valgrind, "--error-exitcode=1", "--leak-check=full", "--show-leak-kinds=all",
                        "--errors-for-leak-kinds=all", str(driver), str(lib), str(version), guid,
                        str(vr["stroke_m"]), str(vr["x_body_m"])], capture_output=True, text=True, timeout=300)
    summary = [line for line in p.stderr.splitlines() if "ERROR SUMMARY" in line or "in use at exit" in line]
    print("\n".join(summary))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "ERROR SUMMARY: 0 errors" in p.stderr
    assert "in use at exit: 0 bytes in 0 blocks" in p.stderr
    assert f"memcheck FMI {version}: ok" in p.stdout
