"""The hostile cases that apply to every FMU: extreme parameters, FMU-state ownership
(foreign, freed, other-FMU and other-instance states), forged serialized states, unfreed
states at fmi2FreeInstance. test_fmi2_cases.py runs each
in its own process, per FMU and platform. Value references come from the model description."""
import ctypes as C
import math
import os
import struct

from fmi2_raw import DISCARD, ERROR, OK, Instance, Library, vrs
from paths import FMUS

EXTREMES = [5e-324, -5e-324, 1e-300, 1e300, -1e300, 1e308, -1e308]


def reals_of(lib):
    return [v for v in lib.md.modelVariables if v.type == "Real"]


def assert_all_finite(s, lib, context):
    real = reals_of(lib)
    out = (C.c_double * len(real))()
    status = s.f("fmi2GetReal", vrs(*[v.valueReference for v in real]), len(real), out)
    assert status == OK, (context, status, lib.text()[-500:])
    bad = [(v.name, x) for v, x in zip(real, out) if not math.isfinite(x)]
    assert not bad, (context, bad)


def case_extreme_parameters_never_give_non_finite_values(lib):
    """Every settable Real at each extreme finite value: initialization is refused
    with a message, or every value is finite, after it and after each OK or Discard step."""
    settable = [v for v in reals_of(lib) if v.causality in ("parameter", "input")
                and v.variability != "constant"]
    for v in settable:
        for x in EXTREMES:
            s = Instance(lib)
            s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
            assert s.set(**{v.name: x}) == OK
            assert s.f("fmi2EnterInitializationMode") == OK
            before = len(lib.messages)
            status = s.f("fmi2ExitInitializationMode")
            if status == ERROR:
                message = lib.messages[-1][4]
                assert len(lib.messages) > before and "nan" not in message.lower(), message
                assert len(message) < 400, f"a number printed in full: {message}"
            else:
                assert status == OK, (v.name, x, status)
                assert_all_finite(s, lib, (v.name, x, "after initialization"))
                t = 0.0
                for _ in range(4):
                    status = s.step(t, 0.5)
                    assert status in (OK, DISCARD), (v.name, x, status, lib.text()[-300:])
                    assert_all_finite(s, lib, (v.name, x, "after a step", status))
                    if status != OK:
                        break
                    t += 0.5
            s.free()


def case_unfreed_fmu_states_are_freed_with_the_instance(lib):
    """Section 2.1.5, fmi2FreeInstance frees all memory of the instance; 20 000
    instances that each leave 5 FMU states unfreed do not grow the process."""
    if os.environ.get("FMU_PLATFORM", "linux64") != "linux64":
        return  # the resident size is this process's only on linux64 (valgrind: memcheck)

    def cycles(n):
        for _ in range(n):
            s = Instance(lib)
            for _ in range(5):
                state = C.c_void_p()
                assert s.f("fmi2GetFMUstate", C.byref(state)) == OK
            s.free()

    def resident_mb():
        return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6

    cycles(2000)  # allocator warm-up
    before = resident_mb()
    cycles(20000)
    grown = resident_mb() - before
    print(f"20000 instances x 5 unfreed FMU states: the process grew by {grown:.2f} MB")
    assert grown < 4.0, f"the process grew by {grown:.1f} MB"


def other_fmu(lib):
    names = (FMUS / "fmus.txt").read_text().split()
    other = next(n for n in names if n != lib.md.modelName)
    return Library(str(FMUS / f"{other}.fmu"))


def case_foreign_freed_and_other_instance_states_are_refused(lib):
    """An fmi2FMUstate of another FMU, of another instance, a freed one or any
    made-up pointer gets fmi2Error with the reason; the instance goes on."""
    s = Instance(lib)
    s.initialize()
    other_lib = other_fmu(lib)
    other = Instance(other_lib, name=b"other")
    other.initialize()
    theirs = C.c_void_p()
    assert other.f("fmi2GetFMUstate", C.byref(theirs)) == OK
    twin = Instance(lib, name=b"twin")
    twin.initialize()
    twins = C.c_void_p()
    assert twin.f("fmi2GetFMUstate", C.byref(twins)) == OK
    mine = C.c_void_p()
    assert s.f("fmi2GetFMUstate", C.byref(mine)) == OK
    freed = C.c_void_p(mine.value)
    assert s.f("fmi2FreeFMUstate", C.byref(mine)) == OK and not mine.value
    garbage = C.create_string_buffer(b"\xff" * 256)
    size = C.c_size_t()
    buf = C.create_string_buffer(4096)
    # A 32-bit handle keeps 6 bits of its FMU's salt (state_store.rs): another FMU's state
    # shares them 1 time in 64 (the controller's and the robot's do since path_road) and is
    # then refused as any handle this instance does not know, "... or is a foreign or
    # corrupted pointer"; a 64-bit one keeps 16 and is told apart.
    wide = os.environ.get("FMU_PLATFORM", "linux64") not in ("linux32", "win32")
    cases = [(theirs, "an FMU state of another FMU" if wide else "a foreign or corrupted pointer"),
             (twins, "belongs to another instance"), (freed, "was freed"),
             (C.c_void_p(C.addressof(garbage)), "a foreign or corrupted pointer"),
             (C.c_void_p(0xDEADBEEF), "a foreign or corrupted pointer"),
             (C.c_void_p(1), "a foreign or corrupted pointer")]
    for state, why in cases:
        for call in (lambda: s.f("fmi2SetFMUstate", state),
                     lambda: s.f("fmi2SerializedFMUstateSize", state, C.byref(size)),
                     lambda: s.f("fmi2SerializeFMUstate", state, buf, 4096),
                     lambda: s.f("fmi2FreeFMUstate", C.byref(C.c_void_p(state.value))),
                     lambda: s.f("fmi2GetFMUstate", C.byref(C.c_void_p(state.value)))):
            assert call() == ERROR, why
            assert why in lib.messages[-1][4], (why, lib.messages[-1])
    assert s.step(0.0, 0.1) == OK, "the refusals changed nothing"
    assert twin.f("fmi2FreeFMUstate", C.byref(twins)) == OK
    assert other.f("fmi2FreeFMUstate", C.byref(theirs)) == OK
    for inst in (s, twin, other):
        inst.free()


def fnv1a(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def forged(raw, patch):
    """The serialized state `raw` with `patch(fields)` applied and a valid checksum. Layout:
    fmi-glue/src/serialize.rs."""
    b = bytearray(raw[:struct.unpack_from("<Q", raw, 12)[0]])
    guid_len = struct.unpack_from("<I", b, 20)[0]
    # then interface u8, standard u8, FMI state u8
    flags = 24 + guid_len + 3
    # flags u8, time f64, start time f64, stop time f64, tolerance f64, then the settable
    # values' count
    n = struct.unpack_from("<I", b, flags + 33)[0]
    fields = {"flags": flags, "start": flags + 9, "stop": flags + 17, "values": flags + 37,
              "n": n}
    patch(b, fields)
    struct.pack_into("<Q", b, len(b) - 8, fnv1a(b[:-8]))
    return bytes(b)


SIZES = {"Real": 8, "Integer": 4, "Boolean": 1}


def settable_offsets(lib, fields, b=None):
    """Byte offset of each settable variable's value in the state, in table order: each
    value by its type (Real f64, Integer i32, Boolean u8, String u32 length + bytes, which
    needs the buffer `b`); "end" is the offset after the last."""
    settable = [v for v in lib.md.modelVariables if v.causality in ("parameter", "input")]
    assert len(settable) == fields["n"]
    offsets, at = {}, fields["values"]
    for v in settable:
        offsets[v.name] = at
        at += SIZES[v.type] if v.type in SIZES else 4 + struct.unpack_from("<I", b, at)[0]
    offsets["end"] = at
    return offsets


def case_forged_states_with_a_valid_checksum_are_refused_at_deserialize(lib):
    """Out-of-range content with a valid checksum is refused by
    fmi2DeSerializeFMUstate with the rule of fmi2SetReal / initialization it breaks, and
    nothing is re-initialized."""
    s = Instance(lib)
    s.initialize()
    assert s.step(0.0, 0.2) == OK
    state, raw = s.save()

    def value(name, x, fmt="<d"):
        return lambda b, f: struct.pack_into(fmt, b, settable_offsets(lib, f, b)[name], x)

    def clear_initialized(b, f):
        b[f["flags"]] &= ~8

    names = {v.name: v for v in lib.md.modelVariables}
    def stop_before_start(b, f):
        b[f["flags"]] |= 1
        struct.pack_into("<d", b, f["stop"], -1.0)

    forgeries = [(clear_initialized, "initialized = false: a forged state"),
                 (stop_before_start, "stop time -1.0 before the start 0.0: a forged state"),
                 (value("m", -1.0), "m = -1 must be finite and > 0"),
                 (value("r", 0.0), "r = 0 must be finite and > 0")]
    if "path_type" in names:
        forgeries.append((value("path_type", 6, "<i"), "path_type = 6 is outside [0, 5]"))
    forgeries = [(p, why) for p, why in forgeries
                 if p in (clear_initialized, stop_before_start) or why.split(" ")[0] in names]
    assert len(forgeries) >= 2
    for patch, why in forgeries:
        out = C.c_void_p()
        bad = forged(raw, patch)
        assert s.f("fmi2DeSerializeFMUstate", bad, len(bad), C.byref(out)) == ERROR, why
        assert why in lib.messages[-1][4], (why, lib.messages[-1])
        assert not out.value
    # a state vector one value short names the model's true number of state values
    def one_short(b, f):
        at = settable_offsets(lib, f, b)["end"]
        m = struct.unpack_from("<I", b, at)[0]
        f["m"] = m
        struct.pack_into("<I", b, at, m - 1)
        del b[at + 4 + 8 * (m - 1):at + 4 + 8 * m]
        struct.pack_into("<Q", b, 12, len(b))

    fields = {}
    short = forged(raw, lambda b, f: (one_short(b, f), fields.update(f)))
    out = C.c_void_p()
    assert s.f("fmi2DeSerializeFMUstate", short, len(short), C.byref(out)) == ERROR
    m = fields["m"]
    assert f"{m - 1} state values, the " in lib.messages[-1][4], lib.messages[-1]
    assert lib.messages[-1][4].endswith(f" has {m}"), (m, lib.messages[-1])
    ok = forged(raw, lambda b, f: None)
    out = C.c_void_p()
    assert s.f("fmi2DeSerializeFMUstate", ok, len(ok), C.byref(out)) == OK, "the unforged one"
    assert s.f("fmi2SetFMUstate", out) == OK
    assert s.step(0.2, 0.1) == OK
    assert_all_finite(s, lib, "after the restore")
    for st in (state, out):
        assert s.f("fmi2FreeFMUstate", C.byref(st)) == OK
    s.free()


def case_components_of_another_fmu_or_freed_are_refused(lib):
    """An fmi2Component of another FMU, one already freed, or any made-up value gets
    fmi2Error (it is a handle, looked up and never read; fmi2FreeInstance of it does
    nothing); the live instances go on."""
    other_lib = other_fmu(lib)
    theirs = Instance(other_lib, name=b"other")
    theirs.initialize()
    out = (C.c_double * 1)()
    first = vrs(lib.md.modelVariables[0].valueReference)
    garbage = C.create_string_buffer(b"\xff" * 4096)
    for c in (theirs.c, C.addressof(garbage), 0xDEADBEEF, 1, 2 ** 32 + 8):
        assert lib.dll.fmi2DoStep(c, 0.0, 0.1, 1) == ERROR
        assert lib.dll.fmi2GetReal(c, first, 1, out) == ERROR
        assert lib.dll.fmi2Reset(c) == ERROR
        lib.dll.fmi2FreeInstance(c)  # not this FMU's: ignored
    assert theirs.step(0.0, 0.1) == OK, "the other FMU's instance is untouched"
    s = Instance(lib)
    s.initialize()
    freed = s.c
    s.free()
    assert lib.dll.fmi2DoStep(freed, 0.0, 0.1, 1) == ERROR
    assert lib.dll.fmi2GetReal(freed, first, 1, out) == ERROR
    lib.dll.fmi2FreeInstance(freed)  # a second free: ignored
    fresh = Instance(lib)
    fresh.initialize()
    assert fresh.step(0.0, 0.1) == OK
    fresh.free()
    theirs.free()


def case_overlapping_calls_from_the_logger_or_threads_are_refused(lib):
    """Calls on one instance must not overlap (section 2.1.2): a logger callback that calls
    back into the instance, or a second thread, gets fmi2Error with the reason; the running
    call completes as if alone."""
    if os.environ.get("FMU_PLATFORM", "linux64") != "linux64":
        return  # the bridge delivers log messages after the call: no overlap to test
    import threading
    from fmi2_raw import LOGGER, Callbacks
    inner = []
    messages = []
    component = [None]

    def logger(env, name, status, category, message):
        messages.append(message.decode())
        if component[0] and not inner:
            inner.append(None)
            out = (C.c_double * 1)()
            inner[0] = (lib.dll.fmi2GetReal(component[0], vrs(0), 1, out),
                        lib.dll.fmi2DoStep(component[0], 0.0, 0.1, 1))
            lib.dll.fmi2FreeInstance(component[0])  # refused: the instance is in a call

    log = LOGGER(logger)
    cb = Callbacks()
    cb.logger = log
    c = lib.dll.fmi2Instantiate(b"overlap", 1, lib.md.guid.encode(), None, C.byref(cb), 0, 0)
    assert c
    component[0] = c
    s = Instance.__new__(Instance)
    s.lib, s.dll, s.c = lib, lib.dll, c
    s.initialize()
    assert s.step(0.0, -1.0) == ERROR, "refused, and its message calls back in"
    assert inner[0] == (ERROR, ERROR), inner
    assert any("fmi2GetReal: called while fmi2DoStep runs on this instance" in m
               for m in messages), messages
    assert any("fmi2FreeInstance: called while fmi2DoStep runs" in m for m in messages)
    assert s.step(0.0, 0.1) == OK, "the instance was neither freed nor changed"
    component[0] = None
    statuses = []
    before = len(messages)

    done = threading.Event()

    def stepper():  # long steps: many internal steps each
        t = 0.1
        for _ in range(20):
            status = lib.dll.fmi2DoStep(c, t, 1.0, 1)
            statuses.append(status)
            t += 1.0 if status == OK else 0.0
        done.set()

    def reader():
        out = (C.c_double * 1)()
        while not done.is_set():
            statuses.append(lib.dll.fmi2GetReal(c, vrs(0), 1, out))

    threads = [threading.Thread(target=stepper), threading.Thread(target=reader)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    t_end = C.c_double()
    assert lib.dll.fmi2GetRealStatus(c, 2, C.byref(t_end)) == OK
    assert set(statuses) <= {OK, ERROR}
    refusals = [m for m in messages[before:] if "runs on this instance" in m]
    assert len(refusals) == statuses.count(ERROR) == len(messages) - before, messages[before:]
    print(f"{statuses.count(ERROR)} of {len(statuses)} threaded calls overlapped and were refused")
    assert s.step(t_end.value, 0.1) in (OK, DISCARD)
    lib.dll.fmi2FreeInstance(c)


CASES = {name[5:]: f for name, f in list(globals().items()) if name.startswith("case_")}

LIBRARY = Library
