# A round stool in four steps:
#   1 seat (upside down) + 4 legs      2 foot ring + 4 screws (inset: a screw)
#   3 4 glides onto the leg ends       4 turn it over (no new part: no unit)
# Frame: the seat's underside is z=0; the legs hang down -z, splayed outwards.
product: stool
steps_per_page: 2
parts:
  seat:
    role: body
    rank: 4
    hand: gripper
    shape:
      - kind: lathe
        profile: [[0, 0], [168, 0], [180, 9], [182, 24], [172, 36], [0, 36]]
  leg:
    role: body
    rank: 3
    hand: gripper
    shape:
      - kind: lathe
        profile: [[0, -450], [13, -450], [18, -14], [18, 0], [8, 0], [8, 16], [0, 16]]
  ring:
    role: body
    rank: 2
    hand: gripper
    shape:
      - {kind: torus, radius: 140, thickness: 14}   # inside the legs, which it touches where they splay
  glide:
    role: body
    rank: 1
    hand: gripper
    scale: 1.4
    shape:
      - {kind: cylinder, radius: 17, height: 7, chamfer: 2, at: [0, 0, -7]}
  screw:
    role: fastener
    rank: 1
    hand: screwdriver
    scale: 1.5
    shape:
      - {kind: screw, diameter: 5, length: 30, head: pan, head_diameter: 10, head_height: 4, tip: pointed}
actions:
  - {main: seat, part: leg, motion: insert}
  - {main: seat, part: ring, motion: place}
  - {main: seat, part: glide, motion: press}
  - {main: "*", part: screw, motion: screw}
steps:
  - main: seat
    pose: [180, 0, 0]
    view: [-50, 28]
    add:
      - {part: leg, ring: {n: 4, radius: 115, phase: 45}, rot: [0, -8, 0], explode: [0, 0, -170]}
  - main: seat
    pose: [180, 0, 0]
    view: [0, 24]
    add:
      - {part: ring, at: [0, 0, -300], explode: [0, 0, -130]}
      - {part: screw, ring: {n: 4, radius: 171, z: -300, phase: 45}, rot: [0, 90, 0], backoff: 70}
    inset: screw
  - main: seat
    pose: [180, 0, 0]
    view: [-62, 34]
    add:
      - {part: glide, ring: {n: 4, radius: 178, z: -446, phase: 45}, rot: [0, -8, 0], explode: [0, 0, -90]}
    inset: glide
  - main: seat
    view: [-55, 20]
    turn: true
