"""Driving the FMU's C ABI through fmpy's low-level FMU2Slave, with a logger that records
what the FMU reports."""
import ctypes
import shutil
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

ENV_TOKEN = 0xC0FFEE


class Recorder:
    """A logger callback that keeps (env, instance name, status, category, message)."""

    def __init__(self):
        self.messages = []
        self.callback = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self.callback
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: None)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: None)
        self.callbacks.componentEnvironment = ctypes.c_void_p(ENV_TOKEN)

    def _log(self, env, name, status, category, message):
        self.messages.append((env, name.decode(), status, category.decode(), message.decode()))

    def text(self):
        return "\n".join(m[4] for m in self.messages)


class Slave:
    """One instantiated FMU2Slave; `with Slave(path) as s:` frees it at the end."""

    def __init__(self, fmu_path, name="robot", logging_on=False):
        self.md = read_model_description(fmu_path)
        self.dir = extract(fmu_path, tempfile.mkdtemp())
        self.recorder = Recorder()
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(callbacks=self.recorder.callbacks, loggingOn=logging_on)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)

    def real(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def initialize(self, start=0.0, stop=None, tolerance=None, **values):
        self.fmu.setupExperiment(tolerance=tolerance, startTime=start, stopTime=stop)
        for name, value in values.items():
            if isinstance(value, int) and self.var[name].type == "Integer":
                self.fmu.setInteger([self.vr[name]], [value])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
