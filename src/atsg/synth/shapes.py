"""The 3D primitives a product's parts are made of, each in its own frame (millimetres, z up).

Every builder returns its pieces: ``(mesh, is_head)`` pairs. ``is_head`` marks what stays drawn of
a fastener once it is inserted (a screw's head); for every other shape all pieces are heads.
Builders are looked up by kind in :data:`BUILDERS`; their keyword arguments are the YAML fields.
Conventions: boxes, slabs and turned shapes stand on z=0 centred on the z axis; a fastener's head sits
on z=0 and its shank points down -z (its insertion direction); a caster's stem points up +z.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Literal

from .geometry import Mesh, hexahedron, lathe, loft, merge, pose, prism, rounded_rect

Piece = tuple[Mesh, bool]
DARK = 70  # the tone of holes and recesses


def _segments(radius: float) -> int:
    return 12 if radius < 6 else 20 if radius < 30 else 36


def box(size: tuple[float, float, float]) -> list[Piece]:
    w, d, h = size
    return [(prism(rounded_rect(w, d, 0.0), h), True)]


def slab(size: tuple[float, float, float], radius: float = 0.0, bevel: float = 0.0) -> list[Piece]:
    """A panel or cushion: a rounded rectangle with bevelled top and bottom edges."""
    w, d, h = size
    b = max(0.0, min(bevel, h / 2 - 1e-3, w / 4, d / 4))
    if b <= 0:
        return [(prism(rounded_rect(w, d, radius), h), True)]
    inner = rounded_rect(w - 2 * b, d - 2 * b, max(0.0, radius - b))
    outer = rounded_rect(w, d, radius)
    return [(loft([(inner, 0.0), (outer, b), (outer, h - b), (inner, h)], crease=35.0), True)]


def cylinder(radius: float, height: float, top: float | None = None, chamfer: float = 0.0) -> list[Piece]:
    rt = radius if top is None else top
    c = max(0.0, min(chamfer, radius / 2, rt / 2, height / 3))
    prof = [(radius - c, 0.0), (radius, c), (rt, height - c), (rt - c, height)] if c else \
        [(radius, 0.0), (rt, height)]
    return [(lathe(prof, _segments(max(radius, rt))), True)]


def tube(radius: float, inner: float, height: float) -> list[Piece]:
    prof = [(inner, 0.0), (radius, 0.0), (radius, height), (inner, height)]
    return [(lathe(prof, _segments(radius), closed=True), True)]


def ball(radius: float) -> list[Piece]:
    prof = [(radius * math.sin(math.pi * i / 12), radius - radius * math.cos(math.pi * i / 12)) for i in range(13)]
    return [(lathe(prof, _segments(radius), crease=40.0), True)]


def torus(radius: float, thickness: float) -> list[Piece]:
    r = thickness / 2
    prof = [(radius + r * math.cos(2 * math.pi * i / 12), r + r * math.sin(2 * math.pi * i / 12)) for i in range(12)]
    return [(lathe(prof, _segments(radius), closed=True, crease=50.0), True)]


def turned(profile: Sequence[tuple[float, float]]) -> list[Piece]:
    """A free lathe profile ``[[radius, z], ...]`` (the YAML kind ``lathe``)."""
    prof = [(float(p[0]), float(p[1])) for p in profile]
    if len(prof) < 2:
        raise ValueError("a profile needs at least 2 points")
    return [(lathe(prof, _segments(max(r for r, _ in prof))), True)]


def wheel(radius: float, width: float) -> list[Piece]:
    """A wheel turning about the x axis, centred on the origin."""
    c = min(width * 0.3, radius * 0.25)
    prof = [(radius * 0.35, 0.0), (radius - c, 0.0), (radius, c), (radius, width - c), (radius - c, width),
            (radius * 0.35, width)]
    hub = [(radius * 0.3, -0.5), (radius * 0.3, width + 0.5)]
    rim = lathe(prof, _segments(radius), closed=False)
    axle = lathe(hub, 12)
    m = merge([rim, axle]).transformed(pose((-width / 2, 0.0, 0.0), (0.0, 90.0, 0.0)))
    return [(m, True)]


def _thread(r: float, length: float, pitch: float, tip: str) -> Mesh:
    root = r * 0.86
    prof: list[tuple[float, float]] = [(0.0, 0.0), (r, 0.0)]
    groups = [0]
    z = 0.0
    end = length - (r if tip == "pointed" else r * 0.25)
    turn = 0
    while z - pitch > -end:
        # One group per turn of thread, alternating: one line per turn, not one per flank.
        prof += [(root, z - pitch * 0.75), (r, z - pitch)]
        groups += [1 + turn % 2, 1 + turn % 2]
        z -= pitch
        turn += 1
    prof.append((r, -end))
    groups.append(1 + turn % 2)
    if tip == "pointed":
        prof.append((0.0, -length))
        groups.append(3)
    else:
        prof += [(r * 0.75, -length), (0.0, -length)]
        groups += [3, 4]
    return lathe(prof, _segments(r), band_groups=groups)


def screw(diameter: float, length: float, head: Literal["pan", "hex", "flat", "socket", "round"] = "pan",
          head_diameter: float | None = None, head_height: float | None = None,
          tip: Literal["flat", "pointed"] = "flat") -> list[Piece]:
    """A screw or bolt: head on z=0 (upwards), threaded shank down to -``length``."""
    r = diameter / 2
    hr = (head_diameter or diameter * 1.9) / 2
    hh = head_height or diameter * 0.65
    recess: list[Mesh] = []
    if head == "hex":
        cap = lathe([(hr, 0.0), (hr, hh * 0.85), (hr * 0.85, hh)], 6, facets=True)
    elif head == "flat":
        cap = lathe([(r, -hh), (hr, 0.0), (hr, hh * 0.12)], _segments(hr))
    elif head == "socket":
        cap = lathe([(hr, 0.0), (hr, hh * 0.9), (hr * 0.9, hh)], _segments(hr))
        recess.append(lathe([(hr * 0.45, hh + 0.01), (hr * 0.45, hh + 0.3)], 6).toned(DARK))
    else:  # pan / round: a dome
        top = 0.55 if head == "pan" else 0.0
        prof = [(hr, 0.0)] + [(hr * math.cos(a), hh * top + hh * (1 - top) * math.sin(a))
                              for a in (math.radians(t) for t in (25, 50, 70, 90))]
        cap = lathe(prof, _segments(hr), crease=40.0)
    if head in ("pan", "flat", "round"):
        top_z = hh * 0.12 if head == "flat" else hh
        arm = hr * 0.55
        for rot in (0.0, 90.0):
            slot = prism(rounded_rect(arm * 2, hr * 0.18, 0.0), 0.3).transformed(pose((0.0, 0.0, top_z), (0, 0, rot)))
            recess.append(slot.toned(DARK))
    pitch = max(0.8, diameter * 0.4)
    shank = _thread(r, length, pitch, tip)
    return [(merge([cap, *recess]), True), (shank, False)]


def nail(diameter: float, length: float, head_diameter: float | None = None) -> list[Piece]:
    r = diameter / 2
    hr = (head_diameter or diameter * 2.4) / 2
    head = lathe([(hr, 0.0), (hr, diameter * 0.35)], _segments(hr))
    shank = lathe([(r, 0.0), (r, -length + diameter * 1.5), (0.0, -length)], _segments(r))
    return [(head, True), (shank, False)]


def dowel(diameter: float, length: float) -> list[Piece]:
    """A fluted wooden dowel standing on z=0 up to ``length``, its flutes drawn as rings."""
    r = diameter / 2
    c = r * 0.3
    prof: list[tuple[float, float]] = [(r - c, 0.0), (r, c)]
    n = max(2, int(length / (diameter * 0.9)))
    for i in range(1, n):
        z = c + (length - 2 * c) * i / n
        prof += [(r, z - 0.6), (r * 0.9, z), (r, z + 0.6)]
    prof += [(r, length - c), (r - c, length)]
    return [(lathe(prof, _segments(r), crease=20.0), True)]


def hole(radius: float) -> list[Piece]:
    """A drilled hole on the z=0 face looking up +z: a thin dark disk just proud of the surface."""
    return [(lathe([(radius, 0.05), (radius, 0.4)], _segments(radius)).toned(DARK), True)]


def star(legs: int = 5, length: float = 330.0, hub_radius: float = 38.0, hub_height: float = 90.0,
         width: float = 52.0, tip_width: float = 36.0, height: float = 48.0, tip_height: float = 30.0) -> list[Piece]:
    """A chair's star base: a hub on the z axis and ``legs`` tapered arms; each arm's caster socket
    opens downwards at radius ``length - tip_width / 2``, z=0."""
    parts: list[Mesh] = [lathe([(hub_radius * 0.85, 0.0), (hub_radius, 8.0), (hub_radius, hub_height - 6.0),
                                (hub_radius * 0.8, hub_height)], _segments(hub_radius))]
    r0 = hub_radius * 0.6
    for i in range(legs):
        a = 2 * math.pi * i / legs
        c, s = math.cos(a), math.sin(a)

        def at(r: float, side: float, z: float, c: float = c, s: float = s) -> tuple[float, float, float]:
            return (r * c - side * s, r * s + side * c, z)

        b0, b1 = hub_height * 0.25, 0.0
        corners = [at(r0, -width / 2, b0), at(length, -tip_width / 2, b1), at(length, tip_width / 2, b1),
                   at(r0, width / 2, b0), at(r0, -width / 2 * 0.8, b0 + height), at(length, -tip_width / 2 * 0.8,
                   b1 + tip_height), at(length, tip_width / 2 * 0.8, b1 + tip_height), at(r0, width / 2 * 0.8,
                   b0 + height)]
        # Bottom 4 then top 4, each counter-clockwise seen from above.
        parts.append(hexahedron([corners[0], corners[1], corners[2], corners[3],
                                 corners[4], corners[5], corners[6], corners[7]]))
        sock = lathe([(tip_width * 0.48, -4.0), (tip_width * 0.5, tip_height + 3.0)], 20)
        parts.append(sock.transformed(pose(at(length - tip_width / 2, 0.0, 0.0))))
    return [(merge(parts), True)]


def caster(wheel_radius: float = 25.0, width: float = 40.0, stem_length: float = 22.0) -> list[Piece]:
    """A twin-wheel caster: stem up from z=0, housing and two wheels below."""
    r = wheel_radius
    stem = lathe([(5.5, 0.0), (5.5, stem_length - 2.0), (4.0, stem_length)], 12)
    housing = slab((width * 0.6, r * 1.7, r * 0.75), radius=r * 0.3, bevel=r * 0.12)[0][0]
    housing = housing.transformed(pose((0.0, -r * 0.25, -r * 0.75)))
    collar = lathe([(9.0, -3.0), (9.0, 0.0)], 16)
    ww = width * 0.38
    wheels = [wheel(r, ww)[0][0].transformed(pose((side * (width / 2 - ww / 2), r * 0.3, -r * 0.95)))
              for side in (-1.0, 1.0)]
    return [(merge([stem, collar, housing, *wheels]), True)]


BUILDERS: dict[str, Callable[..., list[Piece]]] = {
    "box": box,
    "slab": slab,
    "cylinder": cylinder,
    "tube": tube,
    "ball": ball,
    "torus": torus,
    "lathe": turned,
    "wheel": wheel,
    "screw": screw,
    "nail": nail,
    "dowel": dowel,
    "hole": hole,
    "star": star,
    "caster": caster,
}

# Kinds whose inserted state shows only their head pieces (their shank is inside the part).
HEADED = frozenset({"screw", "nail"})


def allen_key(size: float = 6.0, long: float = 90.0, short: float = 28.0) -> Mesh:
    """The L-shaped hex key a tightening step shows: short arm down -z into the screw, long arm along +x."""
    arm = lathe([(size / 2, 0.0), (size / 2, short)], 6, facets=True).transformed(pose((0.0, 0.0, -short * 0.3)))
    bar = lathe([(size / 2, 0.0), (size / 2, long)], 6, facets=True)
    bar = bar.transformed(pose((0.0, 0.0, short * 0.7), (0.0, 90.0, 0.0)))
    return merge([arm, bar])
