product: office-chair
parts:
  base:
    role: body
    rank: 7
    count: 1
    hand: gripper
    templates:
    - templates/base.png
  seat:
    role: body
    rank: 6
    count: 1
    hand: gripper
    templates:
    - templates/seat.png
  back_rest:
    role: body
    rank: 5
    count: 1
    hand: gripper
    templates:
    - templates/back_rest.png
  seat_plate:
    role: body
    rank: 4
    count: 1
    hand: gripper
    templates:
    - templates/seat_plate.png
  cylinder:
    role: body
    rank: 3
    count: 1
    hand: gripper
    templates:
    - templates/cylinder.png
  caster:
    role: body
    rank: 2
    count: 5
    hand: gripper
    templates:
    - templates/caster.png
  screw:
    role: fastener
    rank: 1
    count: 8
    hand: wrench
    templates:
    - templates/screw.png
actions:
- main: seat
  part: seat_plate
  motion: place
- main: seat
  part: back_rest
  motion: place
- main: '*'
  part: screw
  motion: screw
- main: base
  part: caster
  motion: insert
- main: base
  part: cylinder
  motion: insert
- main: base
  part: seat
  motion: insert
