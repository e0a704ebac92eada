"""An FMU library of another platform, called as if loaded with ctypes: the calls go to
`fmu-bridge` (tests/fmu-importer/src/bin/fmu-bridge.rs, cross-built) running under wine or
qemu, which loads the library as an importer does. Arguments are the ctypes objects the
hostile suite passes to a local library: arrays, byref(), string buffers, bytes, None; buffers
are copied there and back, and the FMU's log messages reach the caller's logger callback with
the componentEnvironment it gave. A crash of the bridge fails the call."""
import ctypes as C
import queue
import struct
import subprocess
import sys
import threading

from fmi2_raw import Callbacks


class BridgeDied(RuntimeError):
    pass


def _buffer_of(arg):
    """(address, size, writable) of the memory a pointer argument stands for."""
    if isinstance(arg, bytes):
        return None
    if type(arg).__name__ == "CArgObject":  # C.byref(x)
        arg = arg._obj
    elif isinstance(arg, C._Pointer):
        arg = arg.contents
    return C.addressof(arg), C.sizeof(arg)


class RemoteLibrary:
    """`lib.fmi2DoStep(c, t, h, 1)` etc., for the functions of `signatures`."""

    def __init__(self, command, signatures, env=None):
        self.signatures = signatures
        self.command, self.env = command, env
        self.lock = threading.Lock()
        self.replies_lock = threading.Lock()
        self.slots = []  # (logger, componentEnvironment) per callbacks struct sent
        self.sent = 0
        self._start()

    START_ATTEMPTS = 3
    START_SECONDS = 60

    def _start(self):
        """Starts the bridge and waits until it answers a version call: wine that does not come
        up (silently, seen once in a whole run) is stopped and started again, at most
        START_ATTEMPTS times, START_SECONDS each, then the run fails saying so."""
        version = next(n for n in ("fmi2GetVersion", "fmi3GetVersion") if n in self.signatures)
        frame = struct.pack("<QB", 0, len(version)) + version.encode() + b"\x00"
        for attempt in range(1, self.START_ATTEMPTS + 1):
            self.proc = subprocess.Popen(self.command, stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, env=self.env)
            self.replies, self.dead = {}, None
            self.reader = threading.Thread(target=self._read, daemon=True)
            self.reader.start()
            try:
                self.proc.stdin.write(struct.pack("<I", len(frame)) + frame)
                self.proc.stdin.flush()
                if self._queue(0).get(timeout=self.START_SECONDS) is not None:
                    return
                why = self.dead
            except BrokenPipeError:
                why = "it closed its input"
            except queue.Empty:
                why = f"no answer in {self.START_SECONDS} s"
            self.proc.kill()
            self.proc.wait()
            self.reader.join(timeout=10)
            print(f"remote_fmu: fmu-bridge did not come up ({why}), attempt {attempt} of "
                  f"{self.START_ATTEMPTS}: {' '.join(map(str, self.command))}", file=sys.stderr)
        raise BridgeDied(f"fmu-bridge did not come up in {self.START_ATTEMPTS} attempts of "
                         f"{self.START_SECONDS} s ({why}): {' '.join(map(str, self.command))}")

    def _send(self, frame):
        try:
            self.proc.stdin.write(frame)
            self.proc.stdin.flush()
        except BrokenPipeError:
            raise BridgeDied(f"fmu-bridge ended (exit code {self.proc.wait()})") from None
        self.sent += 1

    def _queue(self, tag):
        with self.replies_lock:
            q = self.replies.setdefault(tag, queue.Queue())
            if self.dead:  # the bridge is gone: no reply will come
                q.put(None)
            return q

    def _read(self):
        out = self.proc.stdout
        while True:
            head = out.read(4)
            if len(head) < 4:
                break
            payload = out.read(struct.unpack("<I", head)[0])
            tag = struct.unpack_from("<Q", payload)[0]
            self._queue(tag).put(payload)
        code = self.proc.wait()
        with self.replies_lock:
            self.dead = f"fmu-bridge ended (exit code {code})"
            for q in self.replies.values():
                q.put(None)

    def close(self):
        self.proc.stdin.close()
        code = self.proc.wait(timeout=60)
        self.reader.join(timeout=10)
        return code

    def __getattr__(self, name):
        if name not in self.signatures:
            raise AttributeError(name)
        return lambda *args: self._call(name, args)

    def _encode(self, argtype, arg, out, backs):
        if arg is None or (isinstance(arg, C._SimpleCData) and arg.value is None):
            out.append(b"\x00")
            return
        if argtype is C.c_int:
            out.append(struct.pack("<Bi", 1, arg.value if isinstance(arg, C._SimpleCData) else arg))
        elif argtype is C.c_double:
            out.append(struct.pack("<Bd", 3, arg.value if isinstance(arg, C._SimpleCData) else arg))
        elif argtype in (C.c_size_t, C.c_void_p, C.c_uint):
            out.append(struct.pack("<BQ", 2, arg.value if isinstance(arg, C._SimpleCData) else arg))
        elif argtype is C.POINTER(Callbacks):
            cb = arg._obj
            self.slots.append((cb.logger, cb.componentEnvironment))
            out.append(struct.pack("<BBQ", 6, bool(cb.logger), len(self.slots)))
        elif argtype is C.POINTER(C.c_char_p):
            strings = list(arg)
            out.append(struct.pack("<BI", 5, len(strings)))
            for s in strings:
                out.append(b"\x00" if s is None else struct.pack("<BI", 1, len(s)) + s)
            backs.append(("strings", arg))
        elif isinstance(arg, bytes):
            data = arg + b"\x00"
            out.append(struct.pack("<BI", 4, len(data)) + data)
            backs.append(("skip", None))
        else:
            address, size = _buffer_of(arg)
            out.append(struct.pack("<BI", 4, size) + C.string_at(address, size))
            backs.append(("buffer", (address, size)))

    def _call(self, name, args):
        if self.dead:
            raise BridgeDied(self.dead)
        restype, argtypes = self.signatures[name]
        tag = threading.get_ident()
        parts, backs = [struct.pack("<QB", tag, len(name)) + name.encode(),
                        struct.pack("<B", len(args))], []
        for argtype, arg in zip(argtypes, args):
            self._encode(argtype, arg, parts, backs)
        payload = b"".join(parts)
        with self.lock:
            self._send(struct.pack("<I", len(payload)) + payload)
        reply = self._queue(tag).get()
        if reply is None:
            raise BridgeDied(f"{name}: {self.dead}")
        return self._decode(reply, backs)

    def _decode(self, reply, backs):
        pos = 8

        def take(n):
            nonlocal pos
            pos += n
            return reply[pos - n:pos]

        def blob():
            return take(struct.unpack("<I", take(4))[0])

        kind = take(1)[0]
        result = {0: lambda: None, 1: lambda: struct.unpack("<i", take(4))[0],
                  2: lambda: struct.unpack("<Q", take(8))[0] or None, 3: blob,
                  4: lambda: None}[kind]()
        for what, target in backs:
            if what == "strings":
                n = struct.unpack("<I", take(4))[0]
                for i in range(n):
                    value = blob() if take(1)[0] else None
                    if target[i] != value:
                        target[i] = value
            else:
                data = blob()
                if what == "buffer":
                    C.memmove(target[0], data, target[1])
        for _ in range(struct.unpack("<I", take(4))[0]):
            slot, status = struct.unpack("<Qi", take(12))
            name, category, message = blob(), blob(), blob()
            logger, env = self.slots[slot - 1]
            logger(env, name, status, category, message)
        return result
