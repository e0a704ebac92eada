"""valgrind memcheck over the native driver (tests/fmu-harness/src/bin/memcheck.rs): a full
co-simulation, a Model Exchange run and the hostile calls, with the library taken from each
built FMU, through the FMI 2.0 functions and (`--fmi3`, from the FMI 3.0 FMU) through the
FMI 3.0 ones. No leak, no invalid access."""
import shutil
import subprocess
import zipfile

import pytest

from fmus import NAMES

from paths import ROOT
DRIVER = ROOT / "target" / "release" / "memcheck"
FMUS = ROOT / "target" / "fmu"

pytestmark = pytest.mark.full


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_valgrind_finds_no_leak_and_no_invalid_access_in(name, fmi, tmp_path):
    assert shutil.which("valgrind"), "valgrind is missing (scripts/test installs it)"
    assert DRIVER.exists(), "build it with cargo build --release -p fmu-harness"
    fmu, folder, flag = ((FMUS / f"{name}.fmu", "linux64", []) if fmi == 2 else
                         (FMUS / "fmi3" / f"{name}.fmu", "x86_64-linux", ["--fmi3"]))
    zipfile.ZipFile(fmu).extractall(tmp_path)
    so = tmp_path / "binaries" / folder / f"{name}.so"
    proc = subprocess.run(
        ["valgrind", "--error-exitcode=99", "--leak-check=full", "--show-leak-kinds=all",
         "--errors-for-leak-kinds=definite,indirect,possible", str(DRIVER), *flag, str(so),
         str(tmp_path / "modelDescription.xml")],
        capture_output=True, text=True, timeout=600)
    report = proc.stderr
    assert proc.returncode == 0, report[-4000:]
    assert "all calls answered as expected" in proc.stdout
    assert "ERROR SUMMARY: 0 errors" in report
    for kind in ("definitely lost", "indirectly lost", "possibly lost"):
        assert f"{kind}: 0 bytes" in report or kind not in report, report[-2000:]
