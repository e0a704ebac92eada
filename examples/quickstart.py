"""Quick start: DiffDriveRobot's parameters with their units and defaults, one of them changed
(the centre of mass 5 cm ahead of the axle), and the lateral error e_y plotted to e_y.png."""
import matplotlib.pyplot as plt
from fmpy import read_model_description, simulate_fmu

fmu = "target/fmu/DiffDriveRobot.fmu"
for v in read_model_description(fmu).modelVariables:
    if v.causality == "parameter":
        print(f"{v.name:12} {v.start:>6} {v.unit or '':10} {v.description}")
result = simulate_fmu(fmu, start_values={"c": 0.05})  # the paper's scenario, c = 5 cm
plt.plot(result["time"], result["e_y"])
plt.xlabel("t [s]"), plt.ylabel("e_y [m]"), plt.savefig("e_y.png")
