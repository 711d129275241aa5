"""A Meshcat recording of robots with real meshes made small: Drake's StaticHtml page sends
each arm's meshes in full, once per arm (two UR5s: 20 MB, two Pandas: 31 MB, mostly the same
COLLADA text twice). `packed_page(html)` keeps each distinct mesh file once, gzip-compressed,
and replays the page's Meshcat commands in their order from the pieces (the command bytes
around each mesh, and the mesh inflated by the browser's DecompressionStream: Chromium 80,
Firefox 113, Safari 16.4). The page still opens offline; smaller pages are left as they are.

A command is Meshcat's msgpack map; a mesh is its `data` field, a msgpack str or bin of more
than MESH_BYTES bytes (the 1-, 2- or 4-byte length header kept with the bytes before it)."""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
import re

PACK_ABOVE = 8_000_000  # bytes of page; smaller pages stay plain (tests and tools read them)
MESH_BYTES = 20_000

_COMMAND = re.compile(
    r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)\s*'
    r"\.then\(res => res\.arrayBuffer\(\)\)\s*"
    r"\.then\(buffer => viewer\.handle_command_bytearray\(new Uint8Array\(buffer\)\)\);"
)
_HEADERS = {0xD9: 1, 0xDA: 2, 0xDB: 4, 0xC4: 1, 0xC5: 2, 0xC6: 4}  # str8/16/32, bin8/16/32
_DATA_KEY = b"\xa4data"

_PLAYER = """
const mmMeshes = {meshes};
const mmCommands = {commands};
const mmInflated = {{}};
function mmBytes(b64) {{ return Uint8Array.from(atob(b64), c => c.charCodeAt(0)); }}
async function mmMesh(index) {{
  if (!(index in mmInflated)) {{
    const stream = new Blob([mmBytes(mmMeshes[index])]).stream()
      .pipeThrough(new DecompressionStream("gzip"));
    mmInflated[index] = new Uint8Array(await new Response(stream).arrayBuffer());
  }}
  return mmInflated[index];
}}
(async () => {{
  for (const pieces of mmCommands) {{
    const parts = [];
    for (const piece of pieces) {{
      parts.push(typeof piece === "number" ? await mmMesh(piece) : mmBytes(piece));
    }}
    const command = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
    let at = 0;
    for (const p of parts) {{ command.set(p, at); at += p.length; }}
    viewer.handle_command_bytearray(command);
  }}
}})();
"""


def _split(command: bytes, meshes: dict) -> list:
    """The command as pieces: bytes (base64 text) and indices of `meshes` (digest -> index)."""
    pieces, at = [], 0
    start = command.find(_DATA_KEY)
    while start >= 0:
        header = start + len(_DATA_KEY)
        size = _HEADERS.get(command[header]) if header < len(command) else None
        if size is not None:
            length = int.from_bytes(command[header + 1 : header + 1 + size], "big")
            begin = header + 1 + size
            if length > MESH_BYTES and begin + length <= len(command):
                mesh = command[begin : begin + length]
                key = hashlib.sha256(mesh).hexdigest()
                if key not in meshes:
                    meshes[key] = (len(meshes), mesh)
                pieces.append(base64.b64encode(command[at:begin]).decode("ascii"))
                pieces.append(meshes[key][0])
                at = begin + length
        start = command.find(_DATA_KEY, max(at, start + 1))
    pieces.append(base64.b64encode(command[at:]).decode("ascii"))
    return pieces


def packed_page(html: str, above: int = PACK_ABOVE) -> str:
    """`html` itself when it is at most `above` bytes or holds no Meshcat commands, else the
    page with every distinct mesh once (see the module)."""
    if len(html.encode("utf-8")) <= above:
        return html
    found = list(_COMMAND.finditer(html))
    if not found:
        return html
    meshes: dict = {}
    commands = [_split(base64.b64decode(m.group(1)), meshes) for m in found]
    ordered = [mesh for _, mesh in sorted(meshes.values(), key=lambda item: item[0])]
    player = _PLAYER.format(
        meshes=json.dumps(
            [base64.b64encode(gzip.compress(m, compresslevel=9, mtime=0)).decode() for m in ordered]
        ),
        commands=json.dumps(commands, separators=(",", ":")),
    )
    return html[: found[0].start()] + player + _strip(html[found[0].start() :])


def _strip(text: str) -> str:
    return _COMMAND.sub("", text)


def commands(page: str) -> list[bytes]:
    """The Meshcat commands a page replays, in order (plain or packed): for tests and tools."""
    found = _COMMAND.findall(page)
    if found:
        return [base64.b64decode(c) for c in found]
    meshes = json.loads(re.search(r"const mmMeshes = (\[.*?\]);\n", page, re.S).group(1))
    pieces = json.loads(re.search(r"const mmCommands = (\[.*?\]);\n", page, re.S).group(1))
    inflated = [gzip.decompress(base64.b64decode(m)) for m in meshes]
    return [
        b"".join(inflated[p] if isinstance(p, int) else base64.b64decode(p) for p in command)
        for command in pieces
    ]
