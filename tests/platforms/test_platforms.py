"""Every platform in every FMU (built by `build-fmu --platform-tests`): each binary is loaded
by the project's native importer built for its platform (LoadLibraryW on Windows) and run
under wine or qemu; its trajectory is compared with linux64's, its exports and imports are
read from the file, a panic inside it comes back as fmi2Fatal, and the Rust unit tests run
there too. The FMI 3.0 FMUs carry the same libraries; each one's FMI 3.0 run gives its FMI 2.0
run bit for bit, on every platform."""
import re
import shutil
import struct
import subprocess
import zipfile

import pytest
from fmpy import supported_platforms

import platform_table as platforms
from fmi3_raw import SIGNATURES3
from platform_table import (BUILT, BUILT_CROSS, FMI3_FOLDERS, MACOS, PLATFORMS, ROOT, command,
                            environment)
from fmi2_raw import CO_SIMULATION, ERROR, FATAL, OK, SIGNATURES, Callbacks
from remote_fmu import RemoteLibrary

from fmus import NAMES as FMUS
# the 44 of FMI 2.0: 25 common, 9 Co-Simulation, 10 Model Exchange (fmi2FunctionTypes.h)
FMI2_FUNCTIONS = set(SIGNATURES)
# the 75 of FMI 3.0.2 (fmi3Functions.h), Scheduled Execution's included
FMI3_FUNCTIONS = set(SIGNATURES3)

# msvcrt (wine's build, like Windows' own) and i386 glibc round a few libm results (atan2,
# sin, cos) differently from x86-64 glibc in the last bit. Measured with
# examples/platform_diff.py at the default (adaptive) solver: DiffDriveRobot's values differ
# in 69 (linux32) and 117 (win64, win32) of 98049, by at most 6.1e-15 relative, and do not
# grow; DiffDrivePlant's only in 2 (linux32) and 5 (Windows) values of der(x) = v cos(theta)
# and der(y) = v sin(theta), by 1.1e-16 (its states are bit-identical). There the
# trajectories must agree to 1e-12. Everything else, aarch64 included, is bit-identical (the
# adaptive solver's step-size rules use no libm function, so every platform takes the same
# steps).
LIBM_ROUNDS_DIFFERENTLY = {
    ("DiffDriveRobot", "linux32"): "i386 glibc's libm",
    ("DiffDriveRobot", "win64"): "msvcrt's libm",
    ("DiffDriveRobot", "win32"): "msvcrt's libm",
    ("DiffDrivePlant", "linux32"): "i386 glibc's sin and cos",
    ("DiffDrivePlant", "win64"): "msvcrt's sin",
    ("DiffDrivePlant", "win32"): "msvcrt's sin",
}


def unzipped(name, tmp_path, fmi=2):
    fmu = ROOT / "target" / "fmu" / ("fmi3" if fmi == 3 else "") / f"{name}.fmu"
    zipfile.ZipFile(fmu).extractall(tmp_path)
    return tmp_path


def run_program(platform, name, *args, timeout=600):
    exe = platforms.program(platform, name)
    assert exe.exists(), f"{exe} is missing: build with build-fmu --platform-tests"
    return subprocess.run(command(platform, name, *args), capture_output=True,
                          env=environment(platform), timeout=timeout)


@pytest.mark.parametrize("name", FMUS)
def test_every_fmu_carries_the_tested_platforms_and_nothing_test_only(name):
    entries = zipfile.ZipFile(ROOT / "target" / "fmu" / f"{name}.fmu").namelist()
    binaries = sorted(e for e in entries if e.startswith("binaries/"))
    expected = [f"binaries/{p}/{name}.{PLATFORMS[p][0]}" for p in BUILT]
    # build-fmu --macos adds the universal macOS library (tests/platforms/test_macos.py)
    expected += [f"binaries/darwin64/{name}.dylib"] * MACOS
    assert binaries == sorted(expected)
    assert not any("bcryptprimitives" in e or "PanicProbe" in e for e in entries)
    # fmpy knows the four FMI 2.0 platforms; aarch64-linux is FMI 3.0's tuple
    assert set(supported_platforms(str(ROOT / "target" / "fmu" / f"{name}.fmu"))) >= {
        "linux32", "linux64", "win32", "win64"} & set(BUILT)


@pytest.mark.parametrize("name", FMUS)
def test_every_fmi3_fmu_carries_the_same_libraries_in_fmi3_folders(name):
    two = zipfile.ZipFile(ROOT / "target" / "fmu" / f"{name}.fmu")
    three = zipfile.ZipFile(ROOT / "target" / "fmu" / "fmi3" / f"{name}.fmu")
    binaries = sorted(e for e in three.namelist() if e.startswith("binaries/"))
    expected = {f"binaries/{FMI3_FOLDERS[p]}/{name}.{PLATFORMS[p][0]}": p for p in BUILT}
    macos = [f"binaries/{a}-darwin/{name}.dylib" for a in ("aarch64", "x86_64")] * MACOS
    assert binaries == sorted([*expected, *macos])
    for entry, platform in expected.items():
        assert three.read(entry) == two.read(f"binaries/{platform}/{name}.{PLATFORMS[platform][0]}")
    # fmpy names FMI 3.0's tuples as FMI 2.0's platforms; its report looks for 32-bit Linux
    # in "i686-linux", not the standard's x86-linux (section 2.5.1.4), which its loader uses
    assert set(supported_platforms(str(ROOT / "target" / "fmu" / "fmi3" / f"{name}.fmu"))) >= {
        "linux64", "win32", "win64"} & set(BUILT)


def trajectory(output):
    rows = [[struct.unpack("<d", bytes.fromhex(v)[::-1])[0] for v in line.split()]
            for line in output.decode().splitlines()]
    assert rows and len({len(r) for r in rows}) == 1, "one row per communication point"
    return rows


@pytest.mark.parametrize("platform", BUILT_CROSS)
@pytest.mark.parametrize("name", FMUS)
def test_each_binary_reproduces_the_linux64_trajectory(name, platform, tmp_path):
    d = unzipped(name, tmp_path)
    xml = d / "modelDescription.xml"
    native = run_program("linux64", "fmu-run", platforms.library_in(d, "linux64", name), xml)
    assert native.returncode == 0, native.stderr.decode()
    other = run_program(platform, "fmu-run", platforms.library_in(d, platform, name), xml)
    assert other.returncode == 0, other.stderr.decode()[-3000:]
    want, got = trajectory(native.stdout), trajectory(other.stdout)
    assert len(got) == len(want) == 2001  # the DefaultExperiment: 20 s at 10 ms
    why = LIBM_ROUNDS_DIFFERENTLY.get((name, platform))
    if why is None:
        assert other.stdout == native.stdout, f"bit-identical on {platform}"
        return
    worst = max(abs(a - b) / max(1.0, abs(a)) for ra, rb in zip(want, got)
                for a, b in zip(ra, rb))
    assert worst <= 1e-12, (platform, why, worst)


@pytest.mark.parametrize("platform", BUILT_CROSS)
def test_each_binary_follows_a_path_file_of_its_resources_as_linux64(platform, tmp_path):
    """fmu-run --path-file s-bend.xodr: DiffDriveRobot reads the OpenDRIVE road of its
    resources/ through the fmuResourceLocation URI (a drive letter's under wine) and follows
    it as on linux64, where the run is not the circle's."""
    d = unzipped("DiffDriveRobot", tmp_path)
    xml = d / "modelDescription.xml"
    args = ("--path-file", "s-bend.xodr")
    native = run_program("linux64", "fmu-run", *args, platforms.library_in(d, "linux64",
                                                                            "DiffDriveRobot"), xml)
    assert native.returncode == 0, native.stderr.decode()
    circle = run_program("linux64", "fmu-run", platforms.library_in(d, "linux64",
                                                                    "DiffDriveRobot"), xml)
    assert circle.stdout != native.stdout, "the file's path, not the circle"
    other = run_program(platform, "fmu-run", *args,
                        platforms.library_in(d, platform, "DiffDriveRobot"), xml)
    assert other.returncode == 0, other.stderr.decode()[-3000:]
    want, got = trajectory(native.stdout), trajectory(other.stdout)
    assert len(got) == len(want) == 2001
    if ("DiffDriveRobot", platform) not in LIBM_ROUNDS_DIFFERENTLY:
        assert other.stdout == native.stdout, f"bit-identical on {platform}"
        return
    worst = max(abs(a - b) / max(1.0, abs(a)) for ra, rb in zip(want, got)
                for a, b in zip(ra, rb))
    assert worst <= 1e-12, (platform, worst)


@pytest.mark.parametrize("platform", BUILT)
@pytest.mark.parametrize("name", FMUS)
def test_each_fmi3_run_gives_the_fmi2_run_bit_for_bit_on(name, platform, tmp_path):
    """fmu-run through the FMI 3.0 functions (fmi3InstantiateCoSimulation, fmi3DoStep with
    its flags checked, fmi3GetFloat64) on the FMI 3.0 FMU's library of the platform, against
    fmu-run through the FMI 2.0 functions on the FMI 2.0 FMU's."""
    d2, d3 = unzipped(name, tmp_path / "2"), unzipped(name, tmp_path / "3", fmi=3)
    two = run_program(platform, "fmu-run", platforms.library_in(d2, platform, name),
                      d2 / "modelDescription.xml")
    assert two.returncode == 0, two.stderr.decode()[-3000:]
    library3 = d3 / "binaries" / FMI3_FOLDERS[platform] / f"{name}.{PLATFORMS[platform][0]}"
    three = run_program(platform, "fmu-run", "--fmi3", library3, d3 / "modelDescription.xml")
    assert three.returncode == 0, three.stderr.decode()[-3000:]
    assert len(trajectory(three.stdout)) == 2001
    assert three.stdout == two.stdout


def pe_tables(path):
    """(exported names, imported DLL names) of a PE file, from mingw's objdump."""
    text = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(path)], capture_output=True,
                          text=True, check=True).stdout
    table = text.split("[Ordinal/Name Pointer] Table")[1].split("\n\n")[0]
    exports = set(re.findall(r"\]\s+(\w+)", table))
    imports = set(re.findall(r"DLL Name: (\S+)", text))
    return exports, imports


def elf_tables(path):
    """(defined dynamic symbols, NEEDED libraries) of an ELF file, from readelf."""
    syms = subprocess.run(["readelf", "--dyn-syms", "-W", str(path)], capture_output=True,
                          text=True, check=True).stdout
    exports = {f[7].split("@")[0] for f in (line.split() for line in syms.splitlines())
               if len(f) >= 8 and f[6] != "UND" and f[4] in ("GLOBAL", "WEAK")
               and f[3] == "FUNC"}
    dynamic = subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True,
                             check=True).stdout
    return exports, set(re.findall(r"Shared library: \[(.+?)\]", dynamic))


# DLLs of every Windows 10 (and later); libgcc, libwinpthread and libstdc++ are not among them
STOCK_WINDOWS_10 = {"KERNEL32.dll", "msvcrt.dll", "ntdll.dll", "USERENV.dll", "WS2_32.dll",
                    "ADVAPI32.dll", "bcryptprimitives.dll", "api-ms-win-core-synch-l1-2-0.dll"}
GLIBC = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2", "ld-linux.so.2",
         "ld-linux-aarch64.so.1"}


@pytest.mark.parametrize("platform", BUILT)
@pytest.mark.parametrize("name", FMUS)
def test_each_library_exports_exactly_the_fmi2_and_fmi3_functions_and_needs_only_system_libraries(
        name, platform, tmp_path):
    path = platforms.library_in(unzipped(name, tmp_path), platform, name)
    if PLATFORMS[platform][0] == "dll":
        exports, imports = pe_tables(path)
        assert imports <= STOCK_WINDOWS_10, imports - STOCK_WINDOWS_10
    else:
        exports, imports = elf_tables(path)
        assert imports <= GLIBC, imports - GLIBC
    wanted = FMI2_FUNCTIONS | FMI3_FUNCTIONS
    assert exports == wanted and len(exports) == 44 + 75, exports ^ wanted


def probe_guid(lib, cb, messages):
    """The probe's GUID (its instantiation token, computed from its table), as the library
    names it when it refuses another one."""
    import ctypes as C
    assert not lib.fmi2Instantiate(b"probe", CO_SIMULATION, b"?", None, C.byref(cb), 0, 0)
    return re.search(rb"does not match this FMU's (\{[0-9a-f-]{36}\})", messages[-1][2]).group(1)


@pytest.mark.parametrize("platform", BUILT)
def test_a_panic_inside_the_library_is_fatal_and_the_process_lives_on(platform):
    import ctypes as C
    ext = PLATFORMS[platform][0]
    probe = platforms.program(platform, "PanicProbe").with_suffix(f".{ext}")
    assert probe.exists(), f"{probe} is missing: build with build-fmu --platform-tests"
    lib = RemoteLibrary(command(platform, "fmu-bridge", probe), SIGNATURES,
                        env=environment(platform))
    messages = []
    from fmi2_raw import LOGGER
    logger = LOGGER(lambda env, name, status, cat, msg: messages.append((status, cat, msg)))
    cb = Callbacks()
    cb.logger = logger
    guid = probe_guid(lib, cb, messages)
    c = lib.fmi2Instantiate(b"probe", CO_SIMULATION, guid, None, C.byref(cb), 0, 0)
    assert c
    assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
    assert lib.fmi2EnterInitializationMode(c) == OK
    assert lib.fmi2ExitInitializationMode(c) == OK
    assert lib.fmi2DoStep(c, 0.0, 0.1, 1) == FATAL
    assert messages[-1] == (FATAL, b"logStatusFatal", b"fmi2DoStep: internal error (panic: "
                            b"deliberate panic inside fmi2DoStep); the instance is unusable")
    assert lib.fmi2DoStep(c, 0.0, 0.1, 1) == ERROR, "fatal: only fmi2FreeInstance is left"
    lib.fmi2FreeInstance(c)
    again = lib.fmi2Instantiate(b"again", CO_SIMULATION, guid, None, C.byref(cb), 0, 0)
    assert again, "the library still serves new instances"
    lib.fmi2FreeInstance(again)
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.close() == 0


@pytest.mark.parametrize("platform", BUILT_CROSS)
def test_the_rust_unit_tests_pass_on(platform):
    # the crates the FMUs are made of (build-fmu's UNIT_TESTED) and every FMU's own: one
    # test executable each
    crates = ["diffdrive-model", "fmi-glue", "model-description", "robot-common", "fmu-registry"]
    crates += [re.search(r'^name = "(.+)"', f.read_text(), re.M).group(1)
               for f in sorted((ROOT / "fmu-src" / "fmus").glob("*/Cargo.toml"))]
    tests = sorted((platforms.PROGRAMS / platform / "unit-tests").glob("*"))
    tests = [t for t in tests if t.name != "bcryptprimitives.dll"]
    assert len(tests) == len(crates), f"{tests}: build with build-fmu --platform-tests"
    passed = 0
    for exe in tests:
        runner = PLATFORMS[platform][1]
        proc = subprocess.run([*runner, str(exe)], capture_output=True, text=True,
                              env=environment(platform), timeout=600, cwd=exe.parent)
        assert proc.returncode == 0, (exe.name, proc.stdout[-3000:], proc.stderr[-3000:])
        result = re.search(r"test result: ok\. (\d+) passed; 0 failed", proc.stdout)
        assert result, proc.stdout[-2000:]
        passed += int(result.group(1))
    # every test of these crates ran: the count of the native run of the same tests
    native = subprocess.run(["cargo", "test", "--quiet", "--lib", "--bins", "--tests",
                             *[a for c in crates for a in ("-p", c)], "--", "--list"],
                            capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert passed == native.stdout.count(": test\n"), native.stdout[-2000:]


@pytest.mark.full
def test_the_runners_are_installed():
    for tool in ("/usr/lib/wine/wine64", "/usr/lib/wine/wine", "/lib/ld-linux.so.2", "qemu-aarch64",
                 "x86_64-w64-mingw32-objdump", "readelf"):
        assert shutil.which(tool), f"{tool} is missing: run scripts/install-cross"


@pytest.mark.full
def test_the_platform_diff_example_reports_every_fmu_on_every_platform():
    import sys
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "platform_diff.py")],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = proc.stdout.splitlines()
    assert len(lines) == len(FMUS) * len(BUILT_CROSS) and BUILT_CROSS
    for line in lines:
        name, platform = line.split()[:2]
        assert (" 0 of " in line) == ((name, platform) not in LIBM_ROUNDS_DIFFERENTLY), line
