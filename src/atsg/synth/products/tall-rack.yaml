# A taller steel rack for the simulation benchmark (about 60 units): the steel rack's parts (same sizes,
# same frame), six shelves, two bolts at each corner of a shelf, the rack lying on its back:
#   1 the bottom shelf takes the four posts and 8 bolts    2 four foot caps
#   3 the top shelf, 8 bolts    4-7 the middle shelves from the bottom up, 8 bolts each
product: tall-rack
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
      - {part: bolt, at: [[311, -128, -463], [311, -128, -447], [311, 128, -463], [311, 128, -447]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -463], [-311, -128, -447], [-311, 128, -463], [-311, 128, -447]],
         rot: [0, -90, 0], backoff: 60}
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
      - {part: bolt, at: [[311, -128, 527], [311, -128, 543], [311, 128, 527], [311, 128, 543]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 527], [-311, -128, 543], [-311, 128, 527], [-311, 128, 543]],
         rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 200], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -263], [311, -128, -247], [311, 128, -263], [311, 128, -247]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -263], [-311, -128, -247], [-311, 128, -263], [-311, 128, -247]],
         rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 400], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -63], [311, -128, -47], [311, 128, -63], [311, 128, -47]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -63], [-311, -128, -47], [-311, 128, -63], [-311, 128, -47]],
         rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 600], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 137], [311, -128, 153], [311, 128, 137], [311, 128, 153]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 137], [-311, -128, 153], [-311, 128, 137], [-311, 128, 153]],
         rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 800], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 337], [311, -128, 353], [311, 128, 337], [311, 128, 353]],
         rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 337], [-311, -128, 353], [-311, 128, 337], [-311, 128, 353]],
         rot: [0, -90, 0], backoff: 60}
