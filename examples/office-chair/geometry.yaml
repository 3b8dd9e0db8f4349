# The product's 3D description for `atsg sim` (written by `atsg synth`): shapes in metres, each
# mesh collided as its convex hull; slots are the instances' poses in the finished product.
schema: atsg-geometry/1
product: office-chair
scale: 0.21
parts:
  base:
  - {mesh: meshes/base-0-0.obj}
  - {mesh: meshes/base-0-1.obj}
  - {mesh: meshes/base-0-2.obj}
  - {mesh: meshes/base-0-3.obj}
  - {mesh: meshes/base-0-4.obj}
  - {mesh: meshes/base-0-5.obj}
  - {mesh: meshes/base-0-6.obj}
  - {mesh: meshes/base-0-7.obj}
  - {mesh: meshes/base-0-8.obj}
  - {mesh: meshes/base-0-9.obj}
  - {mesh: meshes/base-0-10.obj}
  seat:
  - {mesh: meshes/seat-0-0.obj}
  - {mesh: meshes/seat-1-0.obj}
  back_rest:
  - {mesh: meshes/back_rest-0-0.obj}
  - {mesh: meshes/back_rest-1-0.obj}
  - {mesh: meshes/back_rest-2-0.obj}
  seat_plate:
  - {mesh: meshes/seat_plate-0-0.obj}
  - {mesh: meshes/seat_plate-1-0.obj}
  - {mesh: meshes/seat_plate-2-0.obj}
  - {mesh: meshes/seat_plate-3-0.obj}
  - {mesh: meshes/seat_plate-4-0.obj}
  cylinder:
  - {mesh: meshes/cylinder-0-0.obj}
  caster:
  - {mesh: meshes/caster-0-0.obj}
  - {mesh: meshes/caster-0-1.obj}
  - {mesh: meshes/caster-0-2.obj}
  - {mesh: meshes/caster-0-3.obj}
  - {mesh: meshes/caster-0-4.obj}
  - {mesh: meshes/caster-0-5.obj}
  - {mesh: meshes/caster-0-6.obj}
  screw:
  - {mesh: meshes/screw-0-0.obj}
  - {mesh: meshes/screw-0-1.obj}
  - {mesh: meshes/screw-0-2.obj}
slots:
- id: base.0
  type: base
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: null
  build: [0.978148, 0.0, 0.0, -0.207912]
- id: caster.0
  type: caster
  pos: [0.312, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: base.0
- id: caster.1
  type: caster
  pos: [0.096413, 0.29673, 0.0]
  quat: [0.809017, 0.0, 0.0, 0.587785]
  axis: [0.0, 0.0, -1.0]
  parent: base.0
- id: caster.2
  type: caster
  pos: [-0.252413, -0.183389, 0.0]
  quat: [0.309017, -0.0, -0.0, -0.951057]
  axis: [0.0, 0.0, -1.0]
  parent: base.0
- id: caster.3
  type: caster
  pos: [0.096413, -0.29673, 0.0]
  quat: [0.809017, 0.0, 0.0, -0.587785]
  axis: [0.0, 0.0, -1.0]
  parent: base.0
- id: caster.4
  type: caster
  pos: [-0.252413, 0.183389, 0.0]
  quat: [0.309017, 0.0, 0.0, 0.951057]
  axis: [0.0, 0.0, -1.0]
  parent: base.0
- id: cylinder.0
  type: cylinder
  pos: [0.0, 0.0, 0.04]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: base.0
- id: seat.0
  type: seat
  pos: [0.0, 0.0, 0.41]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: base.0
  build: [0.0, 1.0, 0.0, 0.0]
- id: seat_plate.0
  type: seat_plate
  pos: [0.0, 0.0, 0.41]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.0
  type: screw
  pos: [-0.1, -0.04, 0.394]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.1
  type: screw
  pos: [0.1, -0.04, 0.394]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.2
  type: screw
  pos: [-0.1, 0.12, 0.394]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.3
  type: screw
  pos: [0.1, 0.12, 0.394]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: back_rest.0
  type: back_rest
  pos: [0.0, 0.0, 0.41]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: seat.0
- id: screw.4
  type: screw
  pos: [-0.02, -0.15, 0.392]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.5
  type: screw
  pos: [0.02, -0.15, 0.392]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.6
  type: screw
  pos: [-0.02, -0.26, 0.392]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
- id: screw.7
  type: screw
  pos: [0.02, -0.26, 0.392]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: seat.0
mates:
- [back_rest.0, screw.4]
- [back_rest.0, screw.5]
- [back_rest.0, screw.6]
- [back_rest.0, screw.7]
- [base.0, caster.0]
- [base.0, caster.1]
- [base.0, caster.2]
- [base.0, caster.3]
- [base.0, caster.4]
- [base.0, cylinder.0]
- [screw.0, seat.0]
- [screw.0, seat_plate.0]
- [screw.1, seat.0]
- [screw.1, seat_plate.0]
- [screw.2, seat.0]
- [screw.2, seat_plate.0]
- [screw.3, seat.0]
- [screw.3, seat_plate.0]
- [screw.4, seat.0]
- [screw.5, seat.0]
