site:
  name: test-camp
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
places:
  - {id: 1, name: garage, tags: [garage], centroid_m: [0, 0],
     grids: [{name: g1, origin_m: [1, 2], spacing_m: 0.3048, rows: 4, cols: 5, headings: 8}]}
  - {id: 2, name: fuel, tags: [fuel], extent_m: [[0, 0], [4, 0], [4, 3]]}
  - {id: 3, name: tents, tags: [restricted]}
  - {id: 7, name: dome}
edges:
  - [1, 2]
  - [2, 3]
  - [3, 7]
