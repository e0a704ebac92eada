"""The book's "Adding a parameter": its diff, applied as printed to a copy of the repository,
adds max_speed to DiffDriveRobot in three edits, and the FMU built from it declares the
parameter, holds the limit in a run and refuses a negative one by its name."""
import re
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from paths import ROOT
from repo_copy import build_fmus, copy_repository, edited

PAGE = ROOT / "docs" / "src" / "development" / "adding-a-parameter.md"


def the_pages_diff():
    return re.search(r"```diff\n(.*?)```", PAGE.read_text(), re.S).group(1)


def test_the_pages_diff_edits_three_places_in_two_files():
    diff = the_pages_diff()
    files = re.findall(r"^\+\+\+ b/(\S+)$", diff, re.M)
    assert files == ["fmu-src/fmus/diffdrive-robot/src/binding.rs",
                     "fmu-src/model/src/controller.rs"]
    assert len(re.findall(r"^@@ ", diff, re.M)) == 3, "the row, the field, the law"


@pytest.mark.full
def test_the_books_diff_adds_a_parameter(tmp_path):
    repo = tmp_path / "repo"
    before = copy_repository(repo)
    subprocess.run(["git", "apply", "-"], input=the_pages_diff(), text=True, cwd=repo,
                   check=True)
    assert edited(repo, before) == ["fmu-src/fmus/diffdrive-robot/src/binding.rs",
                                    "fmu-src/model/src/controller.rs"]
    build_fmus(repo)
    for fmu in (repo / "target/fmu/DiffDriveRobot.fmu", repo / "target/fmu/fmi3/DiffDriveRobot.fmu"):
        md = read_model_description(str(fmu))
        row = next(v for v in md.modelVariables if v.name == "max_speed")
        assert (row.causality, row.variability, float(row.start), row.unit) == (
            "parameter", "tunable", 0.0, "m/s")
        # the speed loop v' = k_v (min(v_ref, max_speed) - v): v settles at 0.6 m/s, from
        # v(0) = v_ref = 1 m/s, with k_v = 5 1/s, while the robot still follows the circle
        res = simulate_fmu(str(fmu), start_values={"max_speed": 0.6}, output=["v", "e_y"])
        t, v, e_y = res["time"], res["v"], res["e_y"]
        late = t >= 5.0
        assert np.max(np.abs(v[late] - 0.6)) < 1e-3, np.max(np.abs(v[late] - 0.6))
        # ... converging more slowly at the lower speed: e_y(20) = 0.012 m
        assert abs(e_y[-1]) < 0.02 and abs(e_y[-1]) < abs(e_y[t >= 10.0][0]) / 5, e_y[-1]
        # without the limit, the paper's run: v stays at v_ref
        free = simulate_fmu(str(fmu), output=["v"])
        assert np.max(np.abs(free["v"][free["time"] >= 5.0] - 1.0)) < 1e-3
        messages, unzipped = [], tmp_path / fmu.parent.name
        zipfile.ZipFile(fmu).extractall(unzipped)  # fmpy leaves its own copy on an error
        with pytest.raises(Exception, match="ExitInitializationMode"):
            # (FMI 3.0 logs with logging on only)
            simulate_fmu(str(unzipped), start_values={"max_speed": -1.0}, debug_logging=True,
                         logger=lambda *args: messages.append(args[-1]))
        assert any(b"max_speed = -1 must be finite and >= 0" in m for m in messages), messages
