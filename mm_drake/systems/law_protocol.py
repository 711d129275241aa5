"""The frames an isolated law and the loop exchange (mm_drake.systems.isolated, law_worker): a
header of two little-endian uint32 (kind, length) and `length` bytes: float64 arrays, or UTF-8
JSON and text. Nothing is unpickled: what the law's process sends is read as numbers and JSON,
never as code. A frame longer than FRAME_LIMIT is refused."""

from __future__ import annotations

import json
import socket
import struct

import numpy as np

HEADER = struct.Struct("<II")
FRAME_LIMIT = 64 * 2**20  # bytes of one frame (an END_TRIAL of a long trial fits)
TEXT_LIMIT = 2000  # bytes of an error line

# loop -> law
INIT, STEP, START_TRIAL, END_TRIAL, LEARNED, SET_LEARNED, SET_LEARNING, CLOSE = range(1, 9)
# law -> loop
READY, VALUES, ERROR, LOADED = 101, 102, 103, 104


class ProtocolError(RuntimeError):
    """The other side sent something that is not a frame of this protocol, or closed."""


def send(sock: socket.socket, kind: int, payload: bytes = b"") -> None:
    sock.sendall(HEADER.pack(kind, len(payload)) + payload)


def send_json(sock: socket.socket, kind: int, data) -> None:
    send(sock, kind, json.dumps(data, allow_nan=False).encode())


def send_array(sock: socket.socket, kind: int, values) -> None:
    send(sock, kind, np.ascontiguousarray(values, dtype=np.float64).tobytes())


def _exactly(sock: socket.socket, size: int) -> bytes:
    buffer = bytearray(size)
    view, got = memoryview(buffer), 0
    while got < size:
        count = sock.recv_into(view[got:], size - got)
        if not count:
            raise ProtocolError("the other side closed the connection")
        got += count
    return bytes(buffer)


def receive(sock: socket.socket) -> tuple[int, bytes]:
    kind, length = HEADER.unpack(_exactly(sock, HEADER.size))
    if length > FRAME_LIMIT:
        raise ProtocolError(f"a frame of {length} bytes (at most {FRAME_LIMIT})")
    return kind, _exactly(sock, length)


def json_of(payload: bytes):
    try:
        return json.loads(payload.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as error:
        raise ProtocolError(f"not JSON: {error}") from None
