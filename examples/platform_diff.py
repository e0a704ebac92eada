"""How far each platform's binary is from linux64's over the paper's scenario: per FMU and
platform, the number of values (t and every Real at each of the 2001 points) that differ,
the worst relative difference and the variables that differ most. Needs the FMUs and test
programs of `cargo run --release -p build-fmu -- --platform-tests` (scripts/test builds
them). Run: `.venv/bin/python examples/platform_diff.py`."""
import argparse
import collections
import pathlib
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))
import platform_table as platforms  # noqa: E402
from fmus import NAMES  # noqa: E402


def real_names(xml_path):
    """The columns fmu-run prints after t: the Real variables in document order."""
    root = ET.parse(xml_path).getroot()
    return [v.get("name") for v in root.iter("ScalarVariable") if v.find("Real") is not None]


def trajectory(platform, unzipped, name):
    xml = unzipped / "modelDescription.xml"
    proc = subprocess.run(
        platforms.command(platform, "fmu-run", platforms.library_in(unzipped, platform, name),
                          xml), capture_output=True, env=platforms.environment(platform),
        check=True)
    return [[struct.unpack("<d", bytes.fromhex(v)[::-1])[0] for v in line.split()]
            for line in proc.stdout.decode().splitlines()]


def main():
    for name in NAMES:
        with tempfile.TemporaryDirectory() as folder:
            report(name, pathlib.Path(folder))


def report(name, unzipped):
    """One line per cross platform: how many of the FMU's values differ from linux64's."""
    zipfile.ZipFile(ROOT / "target" / "fmu" / f"{name}.fmu").extractall(unzipped)
    columns = ["t"] + real_names(unzipped / "modelDescription.xml")
    reference = trajectory("linux64", unzipped, name)
    for platform in platforms.CROSS:
        differing, worst = collections.Counter(), 0.0
        for want, got in zip(reference, trajectory(platform, unzipped, name)):
            for column, a, b in zip(columns, want, got):
                if a != b:
                    differing[column] += 1
                    worst = max(worst, abs(a - b) / max(1.0, abs(a)))
        total = len(reference) * len(columns)
        most = ", ".join(f"{c} {n}" for c, n in differing.most_common(4))
        print(f"{name:24} {platform:14} {sum(differing.values()):3} of {total} differ, "
              f"worst {worst:.1e} relative{'; ' + most if most else ''}")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
