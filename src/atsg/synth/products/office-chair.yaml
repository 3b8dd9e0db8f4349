# The office chair of the paper's experiment, drawn in six steps like its manual:
#   1 seat (upside down) + seat plate + 4 screws     2 back rest + 4 screws (inset: a screw)
#   3 tightening the screws (the back rest leaves the picture)
#   4 base + 5 casters (one hidden behind the hub)   5 cylinder (inset: the cylinder)
#   6 the seat onto the base
# Frames: the seat's bottom is z=0, its front +y; the base's hub stands on z=0.
product: office-chair
steps_per_page: 2
parts:
  base:
    role: body
    rank: 7
    hand: gripper
    shape:
      - {kind: star, legs: 5, length: 330, hub_radius: 38, hub_height: 90}
  seat:
    role: body
    rank: 6
    hand: gripper
    shape:
      - {kind: slab, size: [480, 460, 85], radius: 110, bevel: 30}
      - {kind: slab, size: [430, 410, 10], radius: 90, bevel: 3, at: [0, 0, -8]}
      - {kind: hole, radius: 4.5, at: [-60, -150, -8], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [60, -150, -8], rot: [180, 0, 0]}
  back_rest:
    role: body
    rank: 5
    hand: gripper
    shape:
      - {kind: box, size: [70, 190, 10], at: [0, -205, -18]}
      - {kind: box, size: [70, 12, 330], at: [0, -306, -18]}
      - {kind: slab, size: [440, 440, 70], radius: 120, bevel: 22, rot: [90, 0, 0], at: [0, -312, 360]}
      - {kind: hole, radius: 4.5, at: [-20, -150, -18], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [20, -150, -18], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [-20, -260, -18], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [20, -260, -18], rot: [180, 0, 0]}
  seat_plate:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [260, 220, 8], at: [0, 40, -16]}
      - {kind: slab, size: [130, 110, 34], radius: 12, bevel: 4, at: [0, 50, -50]}
      - {kind: tube, radius: 22, inner: 15, height: 26, at: [0, 50, -76]}
      - {kind: cylinder, radius: 5, height: 170, rot: [0, 90, 0], at: [60, 80, -32]}
      - {kind: ball, radius: 12, at: [236, 80, -44]}
      - {kind: hole, radius: 4.5, at: [-100, -40, -16], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [100, -40, -16], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [-100, 120, -16], rot: [180, 0, 0]}
      - {kind: hole, radius: 4.5, at: [100, 120, -16], rot: [180, 0, 0]}
  cylinder:
    role: body
    rank: 3
    hand: gripper
    shape:
      - kind: lathe
        profile: [[12, 0], [20, 14], [25, 32], [25, 205], [21, 213], [14, 216], [14, 300], [10, 310]]
  caster:
    role: body
    rank: 2
    hand: gripper
    shape:
      - {kind: caster, wheel_radius: 25, width: 42, stem_length: 24}
  screw:
    role: fastener
    rank: 1
    hand: wrench
    scale: 1.5
    shape:
      - {kind: screw, diameter: 8, length: 28, head: socket, head_diameter: 14, head_height: 6}
actions:
  - {main: seat, part: seat_plate, motion: place}
  - {main: seat, part: back_rest, motion: place}
  - {main: "*", part: screw, motion: screw}
  - {main: base, part: caster, motion: insert}
  - {main: base, part: cylinder, motion: insert}
  - {main: base, part: seat, motion: insert}
steps:
  - main: seat
    pose: [180, 0, 0]
    view: [-62, 34]
    add:
      - {part: seat_plate, explode: [0, 0, -190]}
      - part: screw
        at: [[-100, -40, -16], [100, -40, -16], [-100, 120, -16], [100, 120, -16]]
        rot: [180, 0, 0]
        explode: [0, 0, -330]
  - main: seat
    pose: [180, 0, 0]
    view: [-118, 30]
    add:
      - {part: back_rest, explode: [0, -50, 0]}
      - part: screw
        at: [[-20, -150, -18], [20, -150, -18], [-20, -260, -18], [20, -260, -18]]
        rot: [180, 0, 0]
        explode: [0, 0, -120]
    inset: screw
  - main: seat
    pose: [180, 0, 0]
    view: [-90, 58]
    focus: [seat, seat_plate]
    tighten: screw
  - main: base
    pose: [0, 0, -24]
    view: [-60, 22]
    jitter: [2, 2]
    add:
      - {part: caster, ring: {n: 5, radius: 312, only: [0, 1, 3, 4]}, explode: [0, 0, -150]}
      - {part: caster, ring: {n: 5, radius: 312, only: [2]}, explode: [0, 0, -70]}
  - main: base
    # The base stands as in step 4 (a manual keeps an assembly's pose from one step to the next on it);
    # only the camera moves a little.
    pose: [0, 0, -24]
    view: [-55, 25]
    add:
      - {part: cylinder, at: [0, 0, 40], explode: [0, 0, 230]}
    inset: cylinder
  - main: base
    view: [60, 16]
    add:
      - {assembly: seat, at: [0, 0, 410], explode: [0, 0, 170]}
