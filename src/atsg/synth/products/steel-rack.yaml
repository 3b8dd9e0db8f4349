# The paper's steel rack (examples/steel-rack): four shelves of one type bolted to four corner posts, in
# the steps of its manual, with the rack lying on its back (as such racks are put together):
#   1 the bottom shelf takes the four posts (slid in along their length) and 4 bolts
#   2 four foot caps tapped onto the posts' lower ends        3 the top shelf, 4 bolts
#   4 the first (lower) middle shelf, 4 bolts                 5 the second middle shelf, 4 bolts
# Sizes: a 560 x 280 mm shelf (a steel tray, 30 mm lips), 30 mm square posts 1090 mm long, M6 x 40 bolts.
# Frame: the bottom shelf's; x across the rack, y to its back, z up; the origin at the rack's mid-height
# (the floor is z = -550), so that the rack lies centred on its fixture. Each bolt goes through a post into
# the shelf's side lip, its head outside (along +-x); the shelves are laid in from the front (-y).
product: steel-rack
steps_per_page: 2
parts:
  shelf:
    role: body
    rank: 3
    hand: gripper
    aliases: ["board"]
    shape:
      - {kind: box, size: [560, 280, 30], at: [0, 0, -470]}
  post:
    role: body
    rank: 2
    hand: gripper
    aliases: ["pole"]
    shape:
      - {kind: box, size: [30, 30, 1090]}
  foot:
    role: body
    rank: 1
    hand: mallet
    shape:
      - {kind: box, size: [36, 36, 24], at: [0, 0, -12]}
  bolt:
    role: fastener
    rank: 1
    hand: wrench
    aliases: ["M6"]
    scale: 1.5
    shape:
      - {kind: screw, diameter: 6, length: 40, head: hex, head_diameter: 10, head_height: 4}
actions:
  - {main: "*",   part: "*",  motion: place}
  - {main: "*",   part: bolt, motion: screw}
  - {main: shelf, part: post, motion: insert}
  - {main: shelf, part: foot, motion: tap}
steps:
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 26]
    add:
      - {part: post, at: [[-296, -128, -540], [296, -128, -540], [-296, 128, -540], [296, 128, -540]],
         explode: [0, 0, 250]}
      - {part: bolt, at: [[311, -128, -455], [311, 128, -455]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -455], [-311, 128, -455]], rot: [0, -90, 0], backoff: 60}
    inset: bolt
  - main: shelf
    pose: [-90, 0, -90]
    view: [-40, 20]
    add:
      - {part: foot, at: [[-296, -128, -540], [296, -128, -540], [-296, 128, -540], [296, 128, -540]],
         explode: [0, 0, -80]}
    inset: foot
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 990], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 535], [311, 128, 535]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 535], [-311, 128, 535]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 330], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -125], [311, 128, -125]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -125], [-311, 128, -125]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 660], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 205], [311, 128, 205]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 205], [-311, 128, 205]], rot: [0, -90, 0], backoff: 60}
