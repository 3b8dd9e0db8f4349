# Steel shelving rack: four shelves of one type bolted to four corner posts, foot caps tapped on.
# Counts: the manual's parts list. The bottom shelf is the base every other part is joined to.
product: steel-rack
# Regrouping stays on: the repeated shelf steps are told apart from late-drawn parts by the rule itself.
regroup: true
parts:
  shelf: {role: body,     rank: 3, count: 4,  hand: gripper, aliases: ["board"]}
  post:  {role: body,     rank: 2, count: 4,  hand: gripper, aliases: ["pole"]}
  foot:  {role: body,     rank: 1, count: 4,  hand: mallet}
  bolt:  {role: fastener, rank: 1, count: 16, hand: wrench,  aliases: ["M6"]}
actions:
  - {main: "*",   part: "*",  motion: place}    # a shelf is placed on the rack at its height
  - {main: "*",   part: bolt, motion: screw}    # an exact part beats "*"/"*"
  - {main: shelf, part: post, motion: insert}   # posts stand in the shelf's corner sleeves
  - {main: shelf, part: foot, motion: tap}      # foot caps are tapped onto the posts with a mallet
