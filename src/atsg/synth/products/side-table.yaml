# A side table in the way of the classic flat-pack one, its legs put on one side at a time ("2x"):
#   1 the top (upside down) takes four hanger bolts     2 2x: two legs onto the bolts of one side, then
#   3 a shelf between the legs and four screws             the other side (case c: the same main again)
#   4 turn it over
# Frame: the top's underside is z=0 (it lies upside down in the steps), the legs hang down -z.
product: side-table
steps_per_page: 2
parts:
  top:
    role: body
    rank: 5
    hand: gripper
    shape:
      - {kind: slab, size: [480, 480, 40], radius: 6}
  leg:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [46, 46, 420], at: [0, 0, -420]}
  shelf:
    role: body
    rank: 3
    hand: gripper
    shape:
      - {kind: slab, size: [340, 340, 16], radius: 4}
  bolt:
    role: fastener
    rank: 2
    hand: gripper
    scale: 1.5
    shape:
      - {kind: screw, diameter: 8, length: 60, head: hex, head_diameter: 12, head_height: 6, tip: flat}
  screw:
    role: fastener
    rank: 1
    hand: screwdriver
    scale: 1.6
    shape:
      - {kind: screw, diameter: 4, length: 30, head: pan, head_diameter: 8, head_height: 3, tip: pointed}
actions:
  - {main: "*", part: "*", motion: place}
  - {main: top, part: leg, motion: screw}
  - {main: "*", part: bolt, motion: screw}
  - {main: "*", part: screw, motion: screw}
steps:
  - main: top
    pose: [180, 0, 0]
    view: [-52, 30]
    add:
      - {part: bolt, at: [[200, 200, 0], [200, -200, 0], [-200, 200, 0], [-200, -200, 0]], rot: [180, 0, 0],
         backoff: 90}
  - main: top
    repeat: 2
    pose: [180, 0, 0]
    view: [-48, 26]
    add:
      - {part: leg, at: [[200, 200, 0], [200, -200, 0]], explode: [0, 0, -160]}
  - main: top
    pose: [180, 0, 0]
    view: [-56, 32]
    add:
      - {part: shelf, at: [0, 0, -300], explode: [0, 0, -200]}
      - {part: screw, at: [[150, 150, -300], [150, -150, -300], [-150, 150, -300], [-150, -150, -300]],
         rot: [180, 0, 0], backoff: 80}
  - main: top
    view: [-50, 20]
    turn: true
