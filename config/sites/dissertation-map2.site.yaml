# The dissertation's second topological map (Figure 4.2), as a site description
# for tests of the transition model. The adjacency is reconstructed from the
# routes of Table 4.4: consecutive places on a route are adjacent, except a
# starred place, which the robot was teleported to (Tests 4 and 5). ENTRY WAY,
# ENTRYWAY and ENTRY in the table are one place. 26 places: 12+ offices, the
# hallways, the elevator, the entrances, the patio and the four walkways.
# The building has no geodetic origin in the dissertation; the sample camp's
# origin stands in for it.
site:
  name: dissertation-map2
  origin: {latitude_deg: 75.10, longitude_deg: -42.32, height_m: 2900}
places:
  - {id: 1, name: "O343C", tags: [office, floor-3]}
  - {id: 2, name: "O343D", tags: [office, floor-3]}
  - {id: 3, name: "O343B", tags: [office, floor-3]}
  - {id: 4, name: "HALLWAY 1", tags: [hallway, floor-3]}
  - {id: 5, name: "3BH1", tags: [hallway, floor-3]}
  - {id: 6, name: "HALLWAY 2", tags: [hallway, floor-3]}
  - {id: 7, name: "HALLWAY 3", tags: [hallway, floor-3]}
  - {id: 8, name: "O320", tags: [office, floor-3]}
  - {id: 9, name: "O337", tags: [office, floor-3]}
  - {id: 10, name: "O334", tags: [office, floor-3]}
  - {id: 11, name: "CATWALK3", tags: [hallway, floor-3]}
  - {id: 12, name: "ELEVATOR", tags: [elevator]}
  - {id: 13, name: "1P2", tags: [hallway, floor-1]}
  - {id: 14, name: "ENTRY WAY", tags: [hallway, floor-1]}
  - {id: 15, name: "BACK DOOR", tags: [hallway, floor-1]}
  - {id: 16, name: "PATIO", tags: [outdoor]}
  - {id: 17, name: "O326", tags: [office, floor-3]}
  - {id: 18, name: "O317", tags: [office, floor-3]}
  - {id: 19, name: "O318", tags: [office, floor-3]}
  - {id: 20, name: "O327", tags: [office, floor-3]}
  - {id: 21, name: "O344W", tags: [office, floor-3]}
  - {id: 22, name: "O345", tags: [office, floor-3]}
  - {id: 23, name: "WALKWAY 1", tags: [outdoor]}
  - {id: 24, name: "WALKWAY 2", tags: [outdoor]}
  - {id: 25, name: "WALKWAY 3", tags: [outdoor]}
  - {id: 26, name: "WALKWAY 4", tags: [outdoor]}
edges:
  - [1, 2]   # O343C - O343D
  - [2, 3]   # O343D - O343B
  - [2, 4]   # O343D - HALLWAY 1
  - [4, 5]   # HALLWAY 1 - 3BH1
  - [5, 6]   # 3BH1 - HALLWAY 2
  - [6, 7]   # HALLWAY 2 - HALLWAY 3
  - [6, 8]   # HALLWAY 2 - O320
  - [4, 9]   # HALLWAY 1 - O337
  - [5, 10]   # 3BH1 - O334
  - [5, 11]   # 3BH1 - CATWALK3
  - [11, 12]   # CATWALK3 - ELEVATOR
  - [12, 13]   # ELEVATOR - 1P2
  - [13, 14]   # 1P2 - ENTRY WAY
  - [14, 15]   # ENTRY WAY - BACK DOOR
  - [15, 16]   # BACK DOOR - PATIO
  - [6, 17]   # HALLWAY 2 - O326
  - [6, 18]   # HALLWAY 2 - O317
  - [6, 19]   # HALLWAY 2 - O318
  - [6, 20]   # HALLWAY 2 - O327
  - [4, 21]   # HALLWAY 1 - O344W
  - [4, 22]   # HALLWAY 1 - O345
  - [16, 23]   # PATIO - WALKWAY 1
  - [23, 24]   # WALKWAY 1 - WALKWAY 2
  - [24, 25]   # WALKWAY 2 - WALKWAY 3
  - [25, 26]   # WALKWAY 3 - WALKWAY 4
