"""The dependencies of <ModelStructure> are exact, on the built FMUs (FMI 2.0.5 section 2.2.8).
Through fmpy's Model Exchange interface, each state and input is perturbed at operating points
of several parameter sets, and before initialization each parameter and input: the unknowns
that move are exactly the declared ones, never fewer (a master would miss a dependency) and
never more (a master would see an algebraic loop the physics does not have). A declared
constant or fixed factor is checked to be one. FMI 3.0 declares the same, plus the tunable
parameters."""
import shutil
import tempfile
from ctypes import POINTER, c_double

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from fmus import NAMES
from paths import FMUS

# The parameter sets the perturbations run in: the defaults, and those under which more of the
# equations take part (the coupling's estimates, a chain of clothoids, a path file).
SETS = {
    "DiffDriveRobot": [{}, {"adapt_coupling": True, "c": 0.05, "beta_hat_0": 0.02},
                       {"path_type": 2}, {"path_type": 5, "path_file": "s-bend.xodr"}],
    "DiffDrivePlant": [{}, {"c": 0.05}],
    "AdaptivePathController": [{}, {"adapt_coupling": True, "beta_hat_0": 0.02},
                               {"path_type": 3}, {"path_type": 5, "path_file": "s-bend.xodr"}],
}


def sets(name, md):
    """SETS[name], and every Real parameter and input drawn (seeded) within 20 % of its default
    (0.05 times a draw in [0, 1] where the default is 0), the coupling estimated, on each kind
    of path: where every term of the equations is non-zero."""
    rng = np.random.default_rng(2912)
    names = {v.name: v for v in md.modelVariables}
    paths = [{}]
    if "path_type" in names:
        top = int(names["path_type"].max)
        paths = [{"path_type": t} for t in range(top)] + [{"path_type": top,
                                                           "path_file": "s-bend.xodr"}]
    drawn = []
    for path in paths:
        one = dict(path)
        for v in md.modelVariables:
            if v.causality in ("parameter", "input") and v.type == "Real":
                start = float(v.start)
                one[v.name] = start * rng.uniform(0.8, 1.2) if start else 0.05 * rng.uniform()
        if "adapt_coupling" in names:
            one["adapt_coupling"] = True
        drawn.append(one)
    return SETS[name] + drawn


# a dependency moves an unknown under a 1 % change of the known by more than this, relative and
# absolute (in its unit): rounding moves one that does not by a few ulps
MOVED, FLOOR = 1e-9, 1e-12


def moved(a, b):
    if isinstance(a, float):
        return abs(a - b) > MOVED * (abs(a) + abs(b)) and abs(a - b) > FLOOR
    return a != b


class Model:
    """One FMU2Model in continuous-time mode after `parameters` (dict by name) were set."""

    def __init__(self, name, folder, md, parameters, before_init=None):
        self.md = md
        self.var = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=folder,
                             modelIdentifier=md.modelExchange.modelIdentifier,
                             instanceName="dependencies")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in {**parameters, **(before_init or {})}.items():
            self.set(key, value)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.nx = len(md.derivatives)

    def set(self, name, value):
        v = self.var[name]
        {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
         "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}[v.type](
            [v.valueReference], [value])

    def get(self, name):
        v = self.var[name]
        return {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                "Boolean": self.fmu.getBoolean, "String": self.fmu.getString}[v.type](
            [v.valueReference])[0]

    def states(self):
        x = np.zeros(self.nx)
        self.fmu.getContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.nx)
        return x

    def set_states(self, x):
        x = np.ascontiguousarray(x, dtype=float)
        self.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.nx)

    def derivatives(self):
        dx = np.zeros(self.nx)
        self.fmu.getDerivatives(dx.ctypes.data_as(POINTER(c_double)), self.nx)
        return dx

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture(scope="module", params=NAMES)
def fmu(request):
    path = FMUS / f"{request.param}.fmu"
    folder = extract(path, tempfile.mkdtemp())
    yield request.param, folder, read_model_description(path)
    shutil.rmtree(folder, ignore_errors=True)


def declared(unknowns):
    missing = [u.variable.name for u in unknowns if u.dependencies is None]
    assert not missing, f"no dependencies declared (depends on every known): {missing}"
    return {u.variable.name: {d.name for d in u.dependencies} for u in unknowns}


def kinds(unknowns):
    return {(u.variable.name, d.name): k
            for u in unknowns for d, k in zip(u.dependencies, u.dependenciesKind or [])}


def test_each_state_and_input_moves_exactly_the_declared_outputs_and_derivatives(fmu):
    name, folder, md = fmu
    unknowns = md.outputs + md.derivatives
    states = [u.variable.derivative.name for u in md.derivatives]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    want, kind = declared(unknowns), kinds(unknowns)
    seen = {u: set() for u in want}
    factors = {}  # (unknown, known) -> [(set, factor)]
    rng = np.random.default_rng(29)
    for k, parameters in enumerate(sets(name, md)):
        m = Model(name, folder, md, parameters)
        x0 = m.states()
        u0 = {i: m.get(i) for i in inputs}
        # the start, and two points about it with states and inputs moved by a few per cent
        for point in range(3):
            x = x0 if point == 0 else x0 + 0.03 * (1 + abs(x0)) * rng.uniform(-1, 1, len(x0))
            u = {i: (u0[i] if point == 0 else u0[i] + 0.03 * (1 + abs(u0[i])) * rng.uniform(-1, 1))
                 for i in inputs}

            def at(dx=None, du=None):
                m.set_states(x if dx is None else x + dx)
                for i, value in u.items():
                    m.set(i, value + (du[1] if du and du[0] == i else 0.0))
                m.derivatives()
                return {n: m.get(n) for n in want}

            base = at()
            knowns = [(s, i, None) for i, s in enumerate(states)] + [(i, None, i) for i in inputs]
            for known, index, inp in knowns:
                value = x[index] if inp is None else u[inp]
                results = {}
                for rel in (1e-2, -1e-2, 1e-4, -1e-4):
                    d = rel * (1 + abs(value))
                    if inp is None:
                        dx = np.zeros(m.nx)
                        dx[index] = d
                        results[rel] = at(dx=dx)
                    else:
                        results[rel] = at(du=(inp, d))
                for unknown in want:
                    if unknown == known:
                        continue
                    if any(moved(base[unknown], results[r][unknown]) for r in (1e-2, -1e-2)):
                        seen[unknown].add(known)
                    d = 1e-4 * (1 + abs(value))
                    factor = (results[1e-4][unknown] - results[-1e-4][unknown]) / (2 * d)
                    factors.setdefault((unknown, known), []).append((k, factor))
            at()
        m.close()
    wrong = {u: (seen[u] - want[u], want[u] - seen[u]) for u in want if seen[u] != want[u]}
    assert not wrong, f"(moved but not declared, declared but never moved): {wrong}"
    for (unknown, known), kind_ in kind.items():
        if kind_ in ("constant", "fixed"):
            per_set = {}
            for k, f in factors[(unknown, known)]:
                per_set.setdefault(k, []).append(f)
            for fs in per_set.values():
                assert np.allclose(fs, fs[0], rtol=1e-6, atol=1e-12), (unknown, known, kind_, fs)
            if kind_ == "constant":
                all_f = [f for fs in per_set.values() for f in fs]
                assert np.allclose(all_f, all_f[0], rtol=1e-6, atol=1e-12), (unknown, known)


def alternatives(v, now):
    """Other values of variable `v` (now `now`) before initialization."""
    if v.type == "Boolean":
        return [not now]
    if v.type == "Integer":
        return [x for x in range(int(v.min), int(v.max) + 1) if x != now]
    if v.type == "String":
        return [f for f in ("s-bend.xodr", "chicane.xodr", "warehouse-loop.csv") if f != now]
    return [now + d * (1 + abs(now)) for d in (1e-2, -1e-2)]


def test_each_parameter_and_input_moves_exactly_the_declared_initial_unknowns(fmu):
    name, folder, md = fmu
    want = declared(md.initialUnknowns)
    seen = {u: set() for u in want}
    knowns = [v for v in md.modelVariables if v.causality in ("parameter", "input")]
    for parameters in sets(name, md):
        m = Model(name, folder, md, parameters)
        base = {n: m.get(n) for n in want}
        now = {v.name: m.get(v.name) for v in knowns}
        m.close()
        for v in knowns:
            for value in alternatives(v, now[v.name]):
                try:
                    m = Model(name, folder, md, parameters, before_init={v.name: value})
                except Exception:
                    continue  # refused: e.g. a path type without its file
                for n in want:
                    if moved(base[n], m.get(n)):
                        seen[n].add(v.name)
                m.close()
    wrong = {u: (seen[u] - want[u], want[u] - seen[u]) for u in want if seen[u] != want[u]}
    assert not wrong, f"(moved but not declared, declared but never moved): {wrong}"


def test_fmi3_declares_the_fmi2_dependencies_and_its_tunable_parameters(fmu):
    """After initialization FMI 3.0 lists the tunable parameters among the knowns (they may
    change at events and communication points), not the fixed ones (section 2.2.11: knowns
    "can be changed by the importer in the current state"), as the Reference FMUs do."""
    name, _, md2 = fmu
    md3 = read_model_description(FMUS / "fmi3" / f"{name}.fmu")
    parameters = {v.name for v in md3.modelVariables if v.causality == "parameter"}
    tunable = {v.name for v in md3.modelVariables
               if v.causality == "parameter" and v.variability == "tunable"}
    for unknowns2, unknowns3 in ((md2.outputs, md3.outputs),
                                 (md2.derivatives, md3.derivatives),
                                 (md2.initialUnknowns, md3.initialUnknowns)):
        want = {u: deps for u, deps in declared(unknowns2).items()}
        got = declared(unknowns3)
        if unknowns2 is md2.initialUnknowns:
            assert got == want
        else:
            assert {u: deps - parameters for u, deps in got.items()} == want
            assert all(deps & parameters <= tunable for deps in got.values()), got
    running = {**declared(md3.outputs), **declared(md3.derivatives)}
    assert not tunable or any(deps & tunable for deps in running.values())


def test_the_directional_derivatives_are_nonzero_exactly_where_dependencies_are_declared(fmu):
    """The structure derived again from the exact derivatives (the AD seeds): at the start and
    two points about it of every parameter set, an unknown's derivative on a known is non-zero
    (beyond rounding, 1e-12 of the row) for some point exactly when the known is declared:
    never narrower (a master would miss a dependency), never wider (a declared dependency
    the derivatives never see would be one the code cannot show)."""
    name, folder, md = fmu
    unknowns = md.outputs + md.derivatives
    want = declared(unknowns)
    names = list(want)
    states = [u.variable.derivative.name for u in md.derivatives]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    seen = {u: set() for u in want}
    rng = np.random.default_rng(26)
    for parameters in sets(name, md):
        m = Model(name, folder, md, parameters)
        x0 = m.states()
        u0 = {i: m.get(i) for i in inputs}
        vr = [m.var[n].valueReference for n in names]
        for point in range(3):
            x = x0 if point == 0 else x0 + 0.03 * (1 + abs(x0)) * rng.uniform(-1, 1, len(x0))
            m.set_states(x)
            for i in inputs:
                m.set(i, u0[i] if point == 0 else u0[i] + 0.03 * (1 + abs(u0[i])) * rng.uniform(-1, 1))
            m.fmu.completedIntegratorStep()
            columns = {k: np.array(m.fmu.getDirectionalDerivative(vr, [m.var[k].valueReference],
                                                                  [1.0]))
                       for k in states + inputs}
            row = np.max(np.abs(np.array(list(columns.values()))), axis=0)
            for k, column in columns.items():
                for j, n in enumerate(names):
                    if n != k and abs(column[j]) > 1e-12 * row[j]:
                        seen[n].add(k)
        m.close()
    wrong = {u: (seen[u] - want[u], want[u] - seen[u]) for u in want if seen[u] != want[u]}
    assert not wrong, f"(non-zero but not declared, declared but always zero): {wrong}"


def test_in_initialization_mode_the_derivatives_see_exactly_the_declared_real_knowns(fmu):
    """The same for the initial unknowns, in Initialization Mode, on the Real parameters and
    inputs (a Boolean, Integer or String parameter has no derivative: its dependencies are
    the perturbations' alone)."""
    name, folder, md = fmu
    want = declared(md.initialUnknowns)
    real = {v.name for v in md.modelVariables if v.type == "Real"}
    names = [n for n in want if n in real]
    knowns = [v.name for v in md.modelVariables
              if v.causality in ("parameter", "input") and v.type == "Real"]
    seen = {u: set() for u in names}
    for parameters in sets(name, md):
        fmu2 = FMU2Model(guid=md.guid, unzipDirectory=folder,
                         modelIdentifier=md.modelExchange.modelIdentifier, instanceName="init")
        fmu2.instantiate()
        fmu2.setupExperiment(startTime=0.0)
        var = {v.name: v for v in md.modelVariables}
        for key, value in parameters.items():
            v = var[key]
            {"Real": fmu2.setReal, "Integer": fmu2.setInteger, "Boolean": fmu2.setBoolean,
             "String": fmu2.setString}[v.type]([v.valueReference], [value])
        fmu2.enterInitializationMode()
        vr = [var[n].valueReference for n in names]
        columns = {k: np.array(fmu2.getDirectionalDerivative(vr, [var[k].valueReference], [1.0]))
                   for k in knowns}
        row = np.max(np.abs(np.array(list(columns.values()))), axis=0)
        for k, column in columns.items():
            for j, n in enumerate(names):
                if abs(column[j]) > 1e-12 * row[j]:
                    seen[n].add(k)
        fmu2.freeInstance()
    wrong = {u: (seen[u] - want[u], (want[u] & real) - seen[u]) for u in names
             if seen[u] != want[u] & real}
    assert not wrong, f"(non-zero but not declared, declared but always zero): {wrong}"
