"""The same plant + controller coupling as examples/cosim_master.py, run by libcosim
(libcosimpy): fixed communication step, outputs connected to inputs. libcosim reads a
slave's outputs right after its step, so the controller's torques reach the plant one step
later than in the fmpy master (both are first order in the step). Writes
out/libcosim_<step>.csv and out/libcosim.png and prints the deviation from DiffDriveRobot.

    python examples/cosim_libcosim.py [--step 0.001]
"""
import numpy as np
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from cosim_master import FMUS, MEASURED, RECORDED, TORQUES, run_example


def refs(name):
    md = read_model_description(str(FMUS / f"{name}.fmu"))
    return {v.name: v.valueReference for v in md.modelVariables}


def simulate_libcosim(step, stop=20.0, start=None):
    """Samples every variable of interest at every communication point after the start;
    `start` holds Real start values, each given to the FMUs that have it."""
    log_output_level(CosimLogLevel.WARNING)
    ns = int(round(step * 1e9))
    execution = CosimExecution.from_step_size(step_size=ns)
    plant = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(FMUS / "DiffDrivePlant.fmu"), instance_name="plant"))
    ctrl = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(FMUS / "AdaptivePathController.fmu"), instance_name="ctrl"))
    pv, cv = refs("DiffDrivePlant"), refs("AdaptivePathController")
    for name, value in (start or {}).items():
        for slave, vrs in ((plant, pv), (ctrl, cv)):
            if name in vrs:
                execution.real_initial_value(slave, vrs[name], float(value))
    for name in MEASURED:
        execution.connect_real_variables(plant, pv[name], ctrl, cv[name])
    for name in TORQUES:
        execution.connect_real_variables(ctrl, cv[name], plant, pv[name])
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    n = int(round(stop / step))
    rows = []
    for k in range(1, n + 1):
        assert execution.step(), f"libcosim step {k} failed"
        measured = observer.last_real_values(plant, [pv[m] for m in MEASURED])
        controls = observer.last_real_values(ctrl, [cv[m] for m in TORQUES + RECORDED])
        rows.append([k * step, *measured, *controls])
    names = ["time", *MEASURED, *TORQUES, *RECORDED]
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(names)}


if __name__ == "__main__":
    run_example(simulate_libcosim, "libcosim", "libcosim", __doc__)
