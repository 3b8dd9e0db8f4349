# Colour box with one drawer (a small storage box: two side panels, top and bottom boards, a nailed
# back panel, and a drawer built apart and slid in). Counts: the manual's parts list.
# Ranks: the left side panel is the box's base, the drawer front the drawer's base.
product: color-box
parts:
  side_panel:    {role: body,     rank: 9, count: 2, hand: gripper, aliases: ["SidePanel"]}
  top_board:     {role: body,     rank: 8, count: 1, hand: gripper}
  bottom_board:  {role: body,     rank: 7, count: 1, hand: gripper}
  back_panel:    {role: body,     rank: 6, count: 1, hand: gripper}
  drawer_front:  {role: body,     rank: 5, count: 1, hand: gripper, aliases: ["DF"]}
  drawer_side:   {role: body,     rank: 4, count: 2, hand: gripper}
  drawer_bottom: {role: body,     rank: 3, count: 1, hand: gripper}
  drawer_back:   {role: body,     rank: 2, count: 1, hand: gripper}
  handle:        {role: body,     rank: 1, count: 1, hand: gripper}
  dowel:         {role: fastener, rank: 4, count: 8, hand: gripper}
  cam_lock:      {role: fastener, rank: 3, count: 4, hand: driver,  aliases: ["cam"]}
  screw:         {role: fastener, rank: 2, count: 8, hand: driver}
  nail:          {role: fastener, rank: 1, count: 8, hand: hammer}
actions:
  # Fasteners: one motion whatever they fix (an exact part beats an exact main).
  - {main: "*",          part: dowel,         motion: insert}
  - {main: "*",          part: cam_lock,      motion: lock}
  - {main: "*",          part: screw,         motion: screw}
  - {main: "*",          part: nail,          motion: nail}
  # Boards and panels are placed on the box; the finished drawer is slid in (exact pair wins).
  - {main: side_panel,   part: "*",           motion: place}
  - {main: side_panel,   part: drawer_front,  motion: insert}
  # The drawer: sides, back and handle are placed on the front; the bottom slides into its grooves.
  - {main: drawer_front, part: "*",           motion: place}
  - {main: drawer_front, part: drawer_bottom, motion: slide}
