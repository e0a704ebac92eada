"""The plant + controller system from its SSP archive, target/fmu/DiffDriveSystem.ssp (built
with the FMUs): libcosim loads the components, connections and parameter set from
SystemStructure.ssd, so the run is a few lines. `--variant OffsetCentreOfMass.ssd` runs the
archive's other system description (the centre of mass 0.05 m ahead of the axle) against
DiffDriveRobot at the variant's plant parameters (c = 0.05 m). Writes out/ssp_<step>.csv and
out/ssp.png against DiffDriveRobot (out/ssp_OffsetCentreOfMass_<step>.csv and
out/ssp_OffsetCentreOfMass.png for the variant).

    python examples/cosim_ssp.py [--step 0.001] [--variant OffsetCentreOfMass.ssd]
"""
import pathlib
import tempfile
import zipfile

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from cosim_master import FMUS, MEASURED, RECORDED, TORQUES, run_example

SSP = FMUS / "DiffDriveSystem.ssp"


def simulate_ssp(step, stop=20.0, variant=None, ssp=SSP):
    """The system of `ssp` (or of its `variant` .ssd) run by libcosim at `step`; every
    variable of interest at every communication point after the start."""
    log_output_level(CosimLogLevel.WARNING)
    with tempfile.TemporaryDirectory() as tmp:
        path = str(ssp)
        if variant is not None:  # another .ssd of the archive: libcosim takes its path
            zipfile.ZipFile(ssp).extractall(tmp)
            path = str(pathlib.Path(tmp) / variant)
        execution = CosimExecution.from_ssp_file(path, step_size=int(round(step * 1e9)))
        slaves = {s.name.decode(): s.index for s in execution.slave_infos()}
        plant, ctrl = slaves["plant"], slaves["controller"]
        refs = {i: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
                for i in (plant, ctrl)}
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer)
        rows = []
        for k in range(1, int(round(stop / step)) + 1):
            assert execution.step(), f"libcosim step {k} failed"
            measured = observer.last_real_values(plant, [refs[plant][m] for m in MEASURED])
            controls = observer.last_real_values(ctrl, [refs[ctrl][m] for m in TORQUES + RECORDED])
            rows.append([k * step, *measured, *controls])
    names = ["time", *MEASURED, *TORQUES, *RECORDED]
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(names)}


def variant_parameters(ssp=SSP):
    """{system description: the plant's parameters it sets apart from the default system's}
    for every other .ssd of the archive: DiffDriveRobot runs with these, so that a variant
    is compared with the monolith at the same parameters."""
    import xml.etree.ElementTree as ET
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    archive = zipfile.ZipFile(ssp)

    def plant_values(ssd):
        root = ET.fromstring(archive.read(ssd))
        for component in root.iter(f"{{{ns['ssd']}}}Component"):
            if component.get("name") != "plant":
                continue
            binding = component.find("ssd:ParameterBindings/ssd:ParameterBinding", ns)
            values = ET.fromstring(archive.read(binding.get("source")))
            typed = {"Real": float, "Integer": int, "Boolean": lambda v: v == "true"}
            return {p.get("name"): typed[p[0].tag.split("}")[1]](p[0].get("value"))
                    for p in values.iter(f"{{{ns['ssv']}}}Parameter")}

    default = plant_values("SystemStructure.ssd")
    return {name: {k: v for k, v in plant_values(name).items() if default.get(k) != v}
            for name in archive.namelist()
            if name.endswith(".ssd") and name != "SystemStructure.ssd"}


if __name__ == "__main__":
    run_example(lambda h, variant: simulate_ssp(h, variant=variant), "ssp", "libcosim from SSP",
                __doc__, variants=variant_parameters())
