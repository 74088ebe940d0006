# A scene with a misspelt key (structures[0].two_sidded), for the CLI error test.
site:
  name: bad
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
materials:
  red: {texture: solid, colour: [200, 0, 0]}
structures:
  - {type: panel, centre_m: [5, 0], width_m: 1, height_m: 1, two_sidded: true, facing_deg: 180, material: red}
places:
  - {id: 1, name: field, rect_m: [0, -5, 10, 5]}
