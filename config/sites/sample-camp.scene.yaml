# The sample camp: a synthetic polar camp in the spirit of the NorthGRIP camp,
# for the camp simulator (camploc sim ...; see docs/simulator.md).
#
# Site frame: x east, y north, metres, origin at the geodetic origin. The camp
# is laid out on 40 m cells (cell centres at multiples of 40 m); each place
# is one cell (the garage bays are the two rooms of the garage building),
# and routes run between cell centres, so structures stay off the centre
# lines. Colours are [r, g, b]. Photographs come from Debian's opencv-doc
# examples (or $CAMPLOC_SIM_PHOTOS).
site:
  name: sample-camp
  origin: {latitude_deg: 75.10, longitude_deg: -42.32, height_m: 2900}
ground: {colour: [244, 246, 250], ripple_amplitude: 1.0, ripple_wavelength_m: 1.6, ripple_direction_deg: 35}

materials:
  # snow, canvas, metal
  snow-berm: {texture: snow, colour: [240, 243, 248], repeat_m: [4, 2]}
  snow-roof: {texture: snow, colour: [246, 248, 252], repeat_m: [4, 4], albedo: 1.05}
  canvas-red: {texture: canvas, colour: [185, 38, 32], repeat_m: [3, 2]}
  canvas-yellow: {texture: canvas, colour: [232, 182, 36], repeat_m: [3, 2]}
  canvas-green: {texture: canvas, colour: [58, 104, 62], repeat_m: [3, 2]}
  canvas-blue: {texture: canvas, colour: [38, 78, 168], repeat_m: [3, 2]}
  canvas-orange: {texture: canvas, colour: [236, 118, 28], repeat_m: [3, 2]}
  canvas-white: {texture: canvas, colour: [222, 222, 212], repeat_m: [3, 2]}
  canvas-khaki: {texture: canvas, colour: [150, 140, 96], repeat_m: [3, 2]}
  metal-blue: {texture: corrugated, colour: [36, 72, 140], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-red: {texture: corrugated, colour: [148, 38, 30], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-green: {texture: corrugated, colour: [46, 108, 70], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-orange: {texture: corrugated, colour: [218, 108, 28], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-grey: {texture: corrugated, colour: [118, 124, 130], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-teal: {texture: corrugated, colour: [30, 120, 124], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-silver: {texture: corrugated, colour: [160, 162, 168], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  metal-brown: {texture: corrugated, colour: [110, 70, 40], repeat_m: [2.4, 2.6], size_px: [256, 256]}
  dome-panels: {texture: panels, colour: [226, 228, 232], colour2: [96, 98, 110], repeat_m: [4, 3]}
  rubber-black: {texture: solid, colour: [28, 28, 32], repeat_m: [2, 2]}
  pallet-wood: {texture: wood, colour: [176, 132, 82], repeat_m: [1.2, 1.2]}
  plywood: {texture: wood, colour: [206, 168, 116], repeat_m: [2.4, 1.2], size_px: [512, 256]}
  plywood-dark: {texture: wood, colour: [140, 100, 62], repeat_m: [2.4, 1.2]}
  bamboo: {texture: solid, colour: [196, 166, 96], repeat_m: [0.1, 1]}
  steel: {texture: solid, colour: [96, 100, 108], repeat_m: [1, 1]}
  mast-stripes: {texture: stripes, colour: [210, 40, 30], colour2: [240, 240, 240], repeat_m: [0.3, 3], size_px: [64, 64]}
  barrier: {texture: stripes, colour: [236, 120, 20], colour2: [20, 20, 20], repeat_m: [1.6, 0.6], size_px: [128, 32]}
  runway-marker: {texture: stripes, colour: [240, 96, 20], colour2: [30, 30, 30], repeat_m: [1.2, 1.2], size_px: [64, 64]}
  solar: {texture: checker, colour: [30, 40, 90], colour2: [70, 90, 150], repeat_m: [1, 1], size_px: [64, 64]}
  window-dark: {texture: solid, colour: [40, 52, 64], repeat_m: [1, 1]}
  drum-blue: {texture: sign, colour: [32, 72, 160], colour2: [236, 236, 236], text: "JP-8", size_px: [64, 128], repeat_m: [0.23, 0.88]}
  drum-red: {texture: sign, colour: [170, 36, 30], colour2: [236, 236, 236], text: "AVGAS", size_px: [64, 128], repeat_m: [0.23, 0.88]}
  drum-top: {texture: solid, colour: [120, 124, 128], repeat_m: [0.6, 0.6]}
  concrete: {texture: concrete, colour: [150, 150, 146], repeat_m: [3, 3], interior: true}
  packed-snow: {texture: snow, colour: [226, 228, 232], repeat_m: [6, 6]}
  track-snow: {texture: stripes, colour: [222, 224, 230], colour2: [236, 238, 242], repeat_m: [1.8, 1.8], size_px: [64, 64]}
  flag-red: {texture: solid, colour: [210, 30, 30], repeat_m: [0.45, 0.35]}
  flag-green: {texture: solid, colour: [30, 150, 50], repeat_m: [0.45, 0.35]}
  flag-black: {texture: solid, colour: [25, 25, 25], repeat_m: [0.45, 0.35]}
  flag-blue: {texture: solid, colour: [30, 60, 200], repeat_m: [0.45, 0.35]}
  flag-yellow: {texture: solid, colour: [240, 210, 30], repeat_m: [0.45, 0.35]}
  flag-orange: {texture: solid, colour: [245, 120, 20], repeat_m: [0.45, 0.35]}
  flag-white: {texture: solid, colour: [245, 245, 245], repeat_m: [0.45, 0.35]}
  flag-purple: {texture: solid, colour: [120, 40, 150], repeat_m: [0.45, 0.35]}
  # signs (stencilled text gives keypoints)
  sign-fuel: {texture: sign, colour: [236, 200, 30], colour2: [20, 20, 20], text: "FUEL STATION|NO SMOKING|NO OPEN FLAME", size_px: [512, 256]}
  sign-unload: {texture: sign, colour: [30, 90, 170], colour2: [245, 245, 245], text: "UNLOAD STATION|CARGO ZONE", size_px: [512, 256]}
  sign-dome: {texture: sign, colour: [240, 240, 236], colour2: [170, 30, 30], text: "NGRIP|MAIN DOME|KITCHEN - LAB", size_px: [512, 256]}
  sign-tents: {texture: sign, colour: [200, 30, 30], colour2: [250, 250, 250], text: "RESTRICTED|TENT CITY|QUIET ZONE", size_px: [512, 256]}
  sign-snow: {texture: sign, colour: [30, 110, 200], colour2: [250, 250, 250], text: "RESTRICTED|CLEAN SNOW|NO VEHICLES", size_px: [512, 256]}
  sign-drill: {texture: sign, colour: [236, 120, 20], colour2: [20, 20, 20], text: "RESTRICTED|DRILL TRENCH|AUTHORIZED ONLY", size_px: [512, 256]}
  sign-runway: {texture: sign, colour: [245, 245, 245], colour2: [200, 40, 20], text: "SKIWAY 08/26|KEEP CLEAR", size_px: [512, 256]}
  sign-runway-c: {texture: sign, colour: [240, 200, 30], colour2: [20, 20, 20], text: "SKIWAY|TAXI HOLD", size_px: [512, 256]}
  sign-runway-e: {texture: sign, colour: [250, 250, 250], colour2: [20, 20, 120], text: "RWY 26|NGRIP SKIWAY", size_px: [512, 256]}
  sign-garage: {texture: sign, colour: [90, 96, 104], colour2: [250, 220, 40], text: "GARAGE|VEHICLE WORKSHOP", size_px: [512, 256]}
  sign-met: {texture: sign, colour: [250, 250, 250], colour2: [30, 120, 60], text: "MET STATION|DO NOT DISTURB", size_px: [512, 256]}
  sign-comms: {texture: sign, colour: [40, 40, 48], colour2: [250, 250, 250], text: "COMMS|IRIDIUM - VSAT", size_px: [512, 256]}
  sign-mess: {texture: sign, colour: [30, 100, 60], colour2: [250, 240, 200], text: "MESS HALL|WEATHERHAVEN 3", size_px: [512, 256]}
  sign-gen: {texture: sign, colour: [250, 220, 40], colour2: [200, 20, 20], text: "GENERATOR|HIGH VOLTAGE|400 V", size_px: [512, 256]}
  sign-cargo: {texture: sign, colour: [120, 60, 150], colour2: [250, 250, 250], text: "CARGO LINE|LC-130 PALLETS", size_px: [512, 256]}
  sign-containers: {texture: sign, colour: [20, 120, 124], colour2: [250, 250, 250], text: "STORES|CONTAINERS 1-4", size_px: [512, 256]}
  sign-science: {texture: sign, colour: [250, 250, 250], colour2: [30, 30, 160], text: "SCIENCE TRENCH|CORE STORAGE -25C", size_px: [512, 256]}
  sign-patio: {texture: sign, colour: [170, 120, 70], colour2: [250, 250, 250], text: "PATIO|SUN DECK|NGRIP 2900 M", size_px: [512, 256]}
  sign-route-a: {texture: sign, colour: [25, 25, 25], colour2: [250, 250, 250], text: "ROUTE A|RUNWAY - DOME", size_px: [512, 256]}
  sign-route-b: {texture: sign, colour: [200, 30, 30], colour2: [250, 250, 250], text: "ROUTE B|TENTS - DOME", size_px: [512, 256]}
  sign-route-c: {texture: sign, colour: [30, 150, 50], colour2: [250, 250, 250], text: "ROUTE C|RUNWAY - TENTS", size_px: [512, 256]}
  sign-route-d: {texture: sign, colour: [30, 60, 200], colour2: [250, 250, 250], text: "ROUTE D|DOME - TRENCH", size_px: [512, 256]}
  sign-route-e: {texture: sign, colour: [240, 210, 30], colour2: [20, 20, 20], text: "ROUTE E|DOME - GARAGE", size_px: [512, 256]}
  sign-route-f: {texture: sign, colour: [245, 120, 20], colour2: [20, 20, 20], text: "ROUTE F|GARAGE - FUEL", size_px: [512, 256]}
  stencil-c1: {texture: sign, colour: [36, 72, 140], colour2: [240, 240, 240], text: "NGRIP 01|MAX GROSS 24000 KG", size_px: [512, 256]}
  stencil-c2: {texture: sign, colour: [148, 38, 30], colour2: [240, 240, 240], text: "NGRIP 02|FOOD - KEEP FROZEN", size_px: [512, 256]}
  stencil-c3: {texture: sign, colour: [46, 108, 70], colour2: [240, 240, 240], text: "NGRIP 03|SPARE PARTS", size_px: [512, 256]}
  stencil-c4: {texture: sign, colour: [118, 124, 130], colour2: [240, 240, 240], text: "NGRIP 04|SCIENCE EQUIPMENT", size_px: [512, 256]}
  stencil-c5: {texture: sign, colour: [218, 108, 28], colour2: [20, 20, 20], text: "UNLOAD 05|THIS SIDE UP", size_px: [512, 256]}
  stencil-c6: {texture: sign, colour: [218, 108, 28], colour2: [20, 20, 20], text: "UNLOAD 06|FRAGILE", size_px: [512, 256]}
  sign-ws1: {texture: sign, colour: [250, 250, 250], colour2: [20, 20, 120], text: "WORKSHOP|BAY 1|EYE PROTECTION", size_px: [512, 256], interior: true}
  sign-ws2: {texture: sign, colour: [250, 220, 40], colour2: [20, 20, 20], text: "BAY 2|TRACK SHOP|LIFTING ZONE", size_px: [512, 256], interior: true}
  sign-ws3: {texture: sign, colour: [200, 30, 30], colour2: [250, 250, 250], text: "FIRE EXTINGUISHER|EXIT ->", size_px: [512, 256], interior: true}
  sign-ws4: {texture: sign, colour: [240, 240, 240], colour2: [30, 30, 30], text: "TORQUE 140 NM|CHECK HYDRAULICS|LOG ALL HOURS", size_px: [512, 256], interior: true}
  sign-ws5: {texture: sign, colour: [250, 250, 250], colour2: [200, 30, 30], text: "NO SMOKING|GLYCOL STORE", size_px: [512, 256], interior: true}
  # photographs (posters, boards, crates)
  photo-baboon: {texture: photo, photo: baboon.jpg, size_px: [384, 288], framed: true}
  iphoto-baboon: {texture: photo, photo: baboon.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-fruits: {texture: photo, photo: fruits.jpg, size_px: [384, 288], framed: true}
  iphoto-fruits: {texture: photo, photo: fruits.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-starry-night: {texture: photo, photo: starry_night.jpg, size_px: [384, 288], framed: true}
  iphoto-starry-night: {texture: photo, photo: starry_night.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-building: {texture: photo, photo: building.jpg, size_px: [384, 288], framed: true}
  iphoto-building: {texture: photo, photo: building.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-messi5: {texture: photo, photo: messi5.jpg, size_px: [384, 288], framed: true}
  iphoto-messi5: {texture: photo, photo: messi5.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-graf1: {texture: photo, photo: graf1.png, size_px: [384, 288], framed: true}
  iphoto-graf1: {texture: photo, photo: graf1.png, size_px: [384, 288], framed: true, interior: true}
  photo-leuvena: {texture: photo, photo: leuvenA.jpg, size_px: [384, 288], framed: true}
  iphoto-leuvena: {texture: photo, photo: leuvenA.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-home: {texture: photo, photo: home.jpg, size_px: [384, 288], framed: true}
  iphoto-home: {texture: photo, photo: home.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-butterfly: {texture: photo, photo: butterfly.jpg, size_px: [384, 288], framed: true}
  iphoto-butterfly: {texture: photo, photo: butterfly.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-aero3: {texture: photo, photo: aero3.jpg, size_px: [384, 288], framed: true}
  iphoto-aero3: {texture: photo, photo: aero3.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-happyfish: {texture: photo, photo: HappyFish.jpg, size_px: [384, 288], framed: true}
  iphoto-happyfish: {texture: photo, photo: HappyFish.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-board: {texture: photo, photo: board.jpg, size_px: [384, 288], framed: true}
  iphoto-board: {texture: photo, photo: board.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-box-in-scene: {texture: photo, photo: box_in_scene.png, size_px: [384, 288], framed: true}
  iphoto-box-in-scene: {texture: photo, photo: box_in_scene.png, size_px: [384, 288], framed: true, interior: true}
  photo-stuff: {texture: photo, photo: stuff.jpg, size_px: [384, 288], framed: true}
  iphoto-stuff: {texture: photo, photo: stuff.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-smarties: {texture: photo, photo: smarties.png, size_px: [384, 288], framed: true}
  iphoto-smarties: {texture: photo, photo: smarties.png, size_px: [384, 288], framed: true, interior: true}
  photo-orange: {texture: photo, photo: orange.jpg, size_px: [384, 288], framed: true}
  iphoto-orange: {texture: photo, photo: orange.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-apple: {texture: photo, photo: apple.jpg, size_px: [384, 288], framed: true}
  iphoto-apple: {texture: photo, photo: apple.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-squirrel-cls: {texture: photo, photo: squirrel_cls.jpg, size_px: [384, 288], framed: true}
  iphoto-squirrel-cls: {texture: photo, photo: squirrel_cls.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-pic1: {texture: photo, photo: pic1.png, size_px: [384, 288], framed: true}
  iphoto-pic1: {texture: photo, photo: pic1.png, size_px: [384, 288], framed: true, interior: true}
  photo-notes: {texture: photo, photo: notes.png, size_px: [384, 288], framed: true}
  iphoto-notes: {texture: photo, photo: notes.png, size_px: [384, 288], framed: true, interior: true}
  photo-sudoku: {texture: photo, photo: sudoku.png, size_px: [384, 288], framed: true}
  iphoto-sudoku: {texture: photo, photo: sudoku.png, size_px: [384, 288], framed: true, interior: true}
  photo-cards: {texture: photo, photo: cards.png, size_px: [384, 288], framed: true}
  iphoto-cards: {texture: photo, photo: cards.png, size_px: [384, 288], framed: true, interior: true}
  photo-blox: {texture: photo, photo: blox.jpg, size_px: [384, 288], framed: true}
  iphoto-blox: {texture: photo, photo: blox.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-basketball1: {texture: photo, photo: basketball1.png, size_px: [384, 288], framed: true}
  iphoto-basketball1: {texture: photo, photo: basketball1.png, size_px: [384, 288], framed: true, interior: true}
  photo-imagetextn: {texture: photo, photo: imageTextN.png, size_px: [384, 288], framed: true}
  iphoto-imagetextn: {texture: photo, photo: imageTextN.png, size_px: [384, 288], framed: true, interior: true}
  photo-licenseplate-motion: {texture: photo, photo: licenseplate_motion.jpg, size_px: [384, 288], framed: true}
  iphoto-licenseplate-motion: {texture: photo, photo: licenseplate_motion.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-ela-original: {texture: photo, photo: ela_original.jpg, size_px: [384, 288], framed: true}
  iphoto-ela-original: {texture: photo, photo: ela_original.jpg, size_px: [384, 288], framed: true, interior: true}
  photo-blender-suzanne1: {texture: photo, photo: Blender_Suzanne1.jpg, size_px: [384, 288], framed: true}
  iphoto-blender-suzanne1: {texture: photo, photo: Blender_Suzanne1.jpg, size_px: [384, 288], framed: true, interior: true}
  # garage interior
  pegboard: {texture: pegboard, colour: [176, 150, 110], size_px: [1024, 384], repeat_m: [5.8, 2.2], interior: true}
  pegboard-green: {texture: pegboard, colour: [90, 130, 96], size_px: [1024, 384], repeat_m: [5.8, 2.2], interior: true, seed: 77}
  shelves: {texture: shelves, colour: [200, 120, 30], size_px: [1024, 512], repeat_m: [5.8, 3.0], interior: true}
  shelves-blue: {texture: shelves, colour: [40, 80, 170], size_px: [1024, 512], repeat_m: [5.8, 3.0], interior: true, seed: 91}
  garage-wall: {texture: corrugated, colour: [172, 176, 180], repeat_m: [2.0, 4.6], interior: true}
  garage-wall-2: {texture: corrugated, colour: [196, 186, 150], repeat_m: [2.0, 4.6], interior: true}
  garage-ceiling: {texture: wood, colour: [190, 170, 130], repeat_m: [2.4, 1.2], interior: true}
  floor-paint: {texture: stripes, colour: [232, 200, 30], colour2: [30, 30, 30], repeat_m: [1.2, 0.15], size_px: [64, 16], interior: true}
  bench-wood: {texture: wood, colour: [186, 140, 90], repeat_m: [1.5, 0.9], interior: true}
  toolchest-red: {texture: sign, colour: [180, 30, 28], colour2: [230, 230, 230], text: "SNAP|TOOLS", size_px: [256, 256], interior: true}
  vehicle-red-i: {texture: sign, colour: [190, 36, 30], colour2: [250, 250, 250], text: "PISTENBULLY|PB 330", size_px: [512, 256], interior: true}
  steel-i: {texture: solid, colour: [96, 100, 108], repeat_m: [1, 1], interior: true}
  checker-i: {texture: checker, colour: [20, 20, 20], colour2: [235, 235, 235], size_px: [256, 256], interior: true}
  # vehicles and aircraft
  vehicle-red: {texture: sign, colour: [190, 36, 30], colour2: [250, 250, 250], text: "PISTENBULLY|PB 300", size_px: [512, 256]}
  vehicle-yellow: {texture: sign, colour: [236, 190, 30], colour2: [20, 20, 20], text: "CAT 953|NGRIP", size_px: [512, 256]}
  snowmobile: {texture: sign, colour: [30, 30, 36], colour2: [240, 200, 30], text: "SKI-DOO", size_px: [256, 128]}
  aircraft: {texture: stripes, colour: [200, 30, 30], colour2: [240, 240, 240], repeat_m: [6, 2.2], size_px: [64, 64]}
  aircraft-side: {texture: sign, colour: [240, 240, 240], colour2: [200, 30, 30], text: "KENN BOREK|C-GKBO", size_px: [768, 128]}
  windsock: {texture: stripes, colour: [245, 110, 20], colour2: [245, 245, 245], repeat_m: [0.8, 0.6], size_px: [64, 64]}
  danish-flag: {texture: sign, colour: [200, 16, 46], colour2: [250, 250, 250], text: "+", size_px: [128, 96]}

structures:
  # runway-west (-80, 80): windsock, markers, berm
  - {type: mast, centre_m: [-90, 90], height_m: 6.0, width_m: 0.4, material: mast-stripes}
  - {type: box, centre_m: [-89.2, 90], size_m: [1.6, 0.5, 0.5], yaw_deg: 0, material: windsock, base_m: 5.2}
  - {type: panel, centre_m: [-98, 97], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-90, 97], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-82, 97], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-74, 97], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-66, 97], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: box, centre_m: [-70, 66], size_m: [10, 3, 2.0], yaw_deg: 10, material: snow-berm, top: snow-roof}
  - {type: cylinder, centre_m: [-92, 68], radius_m: 1.2, height_m: 1.6, sides: 12, material: rubber-black, top: snow-roof}
  - {type: panel, centre_m: [-74, 74], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 200, material: sign-runway, post: steel}
  # runway-centre (-40, 80): a parked Twin Otter
  - {type: box, centre_m: [-38, 90], size_m: [12.0, 1.8, 1.8], yaw_deg: 0, material: aircraft, top: aircraft, left: aircraft-side, right: aircraft-side, base_m: 0.6, solid: true}
  - {type: box, centre_m: [-37, 90], size_m: [2.2, 17.0, 0.3], yaw_deg: 0, material: aircraft, top: aircraft, base_m: 2.3, solid: false}
  - {type: box, centre_m: [-44, 90], size_m: [1.2, 0.2, 2.4], yaw_deg: 0, material: aircraft, base_m: 2.2, solid: false}
  - {type: panel, centre_m: [-58, 98], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-50, 98], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-42, 98], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-34, 98], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-26, 98], width_m: 1.2, height_m: 1.2, base_m: 0.0, facing_deg: 270, material: runway-marker, two_sided: true}
  - {type: panel, centre_m: [-52, 70], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 150, material: sign-runway-c, post: steel}
  - {type: drum_rack, centre_m: [-26, 68], rows: 2, cols: 4, yaw_deg: 20, levels: 1, material: drum-red, top: drum-top}
  # runway-east (0, 80): threshold sign, lights, blue flags
  - {type: panel, centre_m: [6, 66], width_m: 3.0, height_m: 1.5, base_m: 1.0, facing_deg: 270, material: sign-runway-e, post: steel}
  - {type: cylinder, centre_m: [-14, 96], radius_m: 0.15, height_m: 1.2, sides: 6, material: flag-blue, top: flag-white}
  - {type: cylinder, centre_m: [-6, 96], radius_m: 0.15, height_m: 1.2, sides: 6, material: flag-blue, top: flag-white}
  - {type: cylinder, centre_m: [2, 96], radius_m: 0.15, height_m: 1.2, sides: 6, material: flag-blue, top: flag-white}
  - {type: cylinder, centre_m: [10, 96], radius_m: 0.15, height_m: 1.2, sides: 6, material: flag-blue, top: flag-white}
  - {type: cylinder, centre_m: [18, 96], radius_m: 0.15, height_m: 1.2, sides: 6, material: flag-blue, top: flag-white}
  - {type: flag_line, from_m: [-18, 94], to_m: [18, 94], spacing_m: 6, material: flag-blue, pole: bamboo}
  - {type: box, centre_m: [12, 70], size_m: [3, 2.4, 2.4], yaw_deg: 30, material: metal-teal, top: snow-roof, front: sign-runway}
  # cargo-line (40, 80): pallets under tarps
  - {type: pad, centre_m: [26, 88], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [26, 88], size_m: [2.6, 2.0, 1.2], yaw_deg: 0, material: canvas-blue, top: snow-roof, base_m: 0.15}
  - {type: pad, centre_m: [34, 88], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [34, 88], size_m: [2.6, 2.0, 1.5], yaw_deg: 0, material: canvas-green, top: snow-roof, base_m: 0.15}
  - {type: pad, centre_m: [46, 88], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [46, 88], size_m: [2.6, 2.0, 1.7999999999999998], yaw_deg: 0, material: canvas-khaki, top: snow-roof, base_m: 0.15}
  - {type: pad, centre_m: [54, 88], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [54, 88], size_m: [2.6, 2.0, 1.2], yaw_deg: 0, material: canvas-blue, top: snow-roof, base_m: 0.15}
  - {type: pad, centre_m: [28, 68], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [28, 68], size_m: [2.6, 2.0, 1.5], yaw_deg: 0, material: canvas-green, top: snow-roof, base_m: 0.15}
  - {type: pad, centre_m: [52, 68], size_m: [2.7, 2.2], yaw_deg: 0, material: pallet-wood}
  - {type: box, centre_m: [52, 68], size_m: [2.6, 2.0, 1.7999999999999998], yaw_deg: 0, material: canvas-khaki, top: snow-roof, base_m: 0.15}
  - {type: panel, centre_m: [40, 72], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 270, material: sign-cargo, post: steel}
  - {type: box, centre_m: [30, 76], size_m: [4.6, 2.5, 1.3], yaw_deg: 0, material: vehicle-yellow, top: steel, base_m: 0.5, solid: true}
  - {type: box, centre_m: [30.0, 75.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 0, material: rubber-black}
  - {type: box, centre_m: [30.0, 77.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 0, material: rubber-black}
  - {type: box, centre_m: [30.9, 76.0], size_m: [1.8, 2.3, 1.0], yaw_deg: 0, material: window-dark, top: vehicle-yellow, base_m: 1.8}
  # met-station (80, 80): mast, instrument boxes, solar panels
  - {type: mast, centre_m: [90, 90], height_m: 12.0, width_m: 0.5, material: mast-stripes}
  - {type: box, centre_m: [70, 90], size_m: [2.0, 1.4, 1.6], yaw_deg: 0, material: canvas-white, top: snow-roof, front: sign-met}
  - {type: panel, centre_m: [68, 68], width_m: 1.8, height_m: 1.2, base_m: 0.6, facing_deg: 200, material: solar}
  - {type: panel, centre_m: [72, 68], width_m: 1.8, height_m: 1.2, base_m: 0.6, facing_deg: 200, material: solar}
  - {type: panel, centre_m: [76, 68], width_m: 1.8, height_m: 1.2, base_m: 0.6, facing_deg: 200, material: solar}
  - {type: cylinder, centre_m: [92, 70], radius_m: 0.6, height_m: 2.0, sides: 10, material: metal-silver, top: steel}
  - {type: box, centre_m: [86, 66], size_m: [1.0, 1.0, 2.2], yaw_deg: 45, material: checker-i}
  # route-runway-tents (-80, 40): green flags, route sign
  - {type: flag_line, from_m: [-77, 22], to_m: [-77, 58], spacing_m: 5, material: flag-green, pole: bamboo}
  - {type: flag_line, from_m: [-83, 22], to_m: [-83, 58], spacing_m: 5, material: flag-green, pole: bamboo}
  - {type: panel, centre_m: [-72, 44], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 180, material: sign-route-c, post: steel}
  - {type: box, centre_m: [-92, 30], size_m: [6, 2.5, 1.5], yaw_deg: 80, material: snow-berm, top: snow-roof}
  # unload-station (-40, 40): containers, ramp, forklift
  - {type: box, centre_m: [-50, 52], size_m: [6.06, 2.44, 2.59], yaw_deg: 0, material: metal-orange, top: snow-roof, left: stencil-c5, right: stencil-c5}
  - {type: box, centre_m: [-50, 28], size_m: [6.06, 2.44, 2.59], yaw_deg: 0, material: metal-orange, top: snow-roof, left: stencil-c6, right: stencil-c6}
  - {type: pad, centre_m: [-30, 50], size_m: [8, 6], yaw_deg: 0, material: plywood}
  - {type: box, centre_m: [-30, 52], size_m: [4, 3, 0.6], yaw_deg: 0, material: plywood-dark, top: plywood}
  - {type: box, centre_m: [-28, 30], size_m: [4.6, 2.5, 1.3], yaw_deg: 90, material: vehicle-yellow, top: steel, base_m: 0.5, solid: true}
  - {type: box, centre_m: [-27.0, 30.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 90, material: rubber-black}
  - {type: box, centre_m: [-29.0, 30.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 90, material: rubber-black}
  - {type: box, centre_m: [-28.0, 30.9], size_m: [1.8, 2.3, 1.0], yaw_deg: 90, material: window-dark, top: vehicle-yellow, base_m: 1.8}
  - {type: panel, centre_m: [-34, 40], width_m: 2.4, height_m: 1.2, base_m: 1.0, facing_deg: 90, material: sign-unload, post: steel}
  - {type: drum_rack, centre_m: [-52, 40], rows: 2, cols: 2, yaw_deg: 0, levels: 1, material: drum-blue, top: drum-top}
  # route-runway-dome (0, 40): black flags, route sign
  - {type: flag_line, from_m: [3, 22], to_m: [3, 58], spacing_m: 5, material: flag-black, pole: bamboo}
  - {type: flag_line, from_m: [-3, 22], to_m: [-3, 58], spacing_m: 5, material: flag-black, pole: bamboo}
  - {type: panel, centre_m: [8, 46], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 180, material: sign-route-a, post: steel}
  - {type: cylinder, centre_m: [-10, 30], radius_m: 0.5, height_m: 3.0, sides: 8, material: steel}
  # container-row (40, 40): four stores containers
  - {type: box, centre_m: [28, 52], size_m: [6.06, 2.44, 2.59], yaw_deg: 90, material: metal-blue, top: snow-roof, left: stencil-c1, right: stencil-c1}
  - {type: box, centre_m: [34, 52], size_m: [6.06, 2.44, 2.59], yaw_deg: 90, material: metal-red, top: snow-roof, left: stencil-c2, right: stencil-c2}
  - {type: box, centre_m: [46, 52], size_m: [6.06, 2.44, 2.59], yaw_deg: 90, material: metal-green, top: snow-roof, left: stencil-c3, right: stencil-c3}
  - {type: box, centre_m: [52, 52], size_m: [6.06, 2.44, 2.59], yaw_deg: 90, material: metal-grey, top: snow-roof, left: stencil-c4, right: stencil-c4}
  - {type: panel, centre_m: [40, 30], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 90, material: sign-containers, post: steel}
  - {type: box, centre_m: [30, 28], size_m: [8, 2, 1.2], yaw_deg: 0, material: snow-berm, top: snow-roof}
  # comms-masts (80, 40): masts, hut, dish
  - {type: mast, centre_m: [70, 52], height_m: 15.0, width_m: 0.4, material: mast-stripes}
  - {type: mast, centre_m: [90, 52], height_m: 15.0, width_m: 0.4, material: mast-stripes}
  - {type: box, centre_m: [88, 28], size_m: [3.0, 2.4, 2.4], yaw_deg: 0, material: metal-silver, top: snow-roof, front: sign-comms}
  - {type: cylinder, centre_m: [72, 28], radius_m: 1.4, height_m: 0.3, sides: 16, material: canvas-white, top: canvas-white}
  - {type: box, centre_m: [72, 28], size_m: [0.3, 0.3, 1.6], yaw_deg: 0, material: steel}
  - {type: flag_line, from_m: [62, 46], to_m: [98, 46], spacing_m: 6, material: flag-purple, pole: bamboo}
  # tent-city (-80, 0): restricted; yellow and red sleeping tents
  - {type: tent, centre_m: [-94, 12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: -20, material: canvas-red}
  - {type: tent, centre_m: [-88, 12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: -3, material: canvas-yellow}
  - {type: tent, centre_m: [-82, 14], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: 14, material: canvas-yellow}
  - {type: tent, centre_m: [-72, 12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: -9, material: canvas-red}
  - {type: tent, centre_m: [-66, 14], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: 8, material: canvas-yellow}
  - {type: tent, centre_m: [-94, -12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: -15, material: canvas-yellow}
  - {type: tent, centre_m: [-86, -13], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: 2, material: canvas-red}
  - {type: tent, centre_m: [-74, -12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: 19, material: canvas-yellow}
  - {type: tent, centre_m: [-67, -12], size_m: [2.6, 2.2, 0.4], ridge_m: 1.6, yaw_deg: -4, material: canvas-yellow}
  - {type: panel, centre_m: [-76, 5], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 270, material: sign-tents, post: steel}
  - {type: flag_line, from_m: [-98, 6], to_m: [-62, 6], spacing_m: 6, material: flag-red, pole: bamboo}
  # route-tents-dome (-40, 0): red flags, route sign
  - {type: flag_line, from_m: [-58, 3], to_m: [-22, 3], spacing_m: 5, material: flag-red, pole: bamboo}
  - {type: flag_line, from_m: [-58, -3], to_m: [-22, -3], spacing_m: 5, material: flag-red, pole: bamboo}
  - {type: panel, centre_m: [-44, 8], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 270, material: sign-route-b, post: steel}
  - {type: box, centre_m: [-30, -12], size_m: [6, 2, 1.4], yaw_deg: 15, material: snow-berm, top: snow-roof}
  # main-dome (0, 0): the geodesic main dome, flagpole, sign
  - {type: dome, centre_m: [10, 10], radius_m: 8, sides: 14, rows: 3, material: dome-panels, top: snow-roof, door: sign-dome}
  - {type: mast, centre_m: [-10, 10], height_m: 7.0, width_m: 0.08, material: steel}
  - {type: panel, centre_m: [-10, 10], width_m: 1.5, height_m: 1.0, base_m: 5.8, facing_deg: 200, material: danish-flag, two_sided: true}
  - {type: panel, centre_m: [-8, -6], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 90, material: sign-dome, post: steel}
  - {type: box, centre_m: [12, -12], size_m: [4, 2.5, 2.2], yaw_deg: 0, material: plywood, top: snow-roof, front: photo-building}
  # mess-hall (40, 0): Weatherhaven tent on a deck, stovepipe
  - {type: pad, centre_m: [42, 12], size_m: [18, 8], yaw_deg: 0, material: plywood}
  - {type: tent, centre_m: [42, 12], size_m: [16, 6, 2.2], ridge_m: 4.0, yaw_deg: 0, material: canvas-green, roof: canvas-green}
  - {type: cylinder, centre_m: [46, 15.5], radius_m: 0.15, height_m: 5.0, sides: 6, material: steel}
  - {type: panel, centre_m: [30, -6], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 90, material: sign-mess, post: steel}
  - {type: box, centre_m: [50, -12], size_m: [2.0, 2.0, 1.2], yaw_deg: 0, material: plywood-dark, top: snow-roof, front: photo-fruits}
  # generator-shed (80, 0): shed, tank, exhaust
  - {type: box, centre_m: [90, 10], size_m: [5, 3.5, 2.8], yaw_deg: 0, material: metal-brown, top: snow-roof, front: sign-gen, back: sign-gen}
  - {type: cylinder, centre_m: [70, 12], radius_m: 1.1, height_m: 2.2, sides: 12, material: metal-green, top: steel}
  - {type: cylinder, centre_m: [92, -8], radius_m: 0.12, height_m: 4.0, sides: 6, material: steel}
  - {type: box, centre_m: [88, -12], size_m: [2.0, 1.2, 1.4], yaw_deg: 0, material: metal-orange, top: snow-roof}
  - {type: flag_line, from_m: [62, -6], to_m: [98, -6], spacing_m: 6, material: flag-yellow, pole: bamboo}
  # snow-gathering (-80, -40): restricted clean-snow pit and melter
  - {type: box, centre_m: [-92, -28], size_m: [9, 2.5, 1.8], yaw_deg: 0, material: snow-berm, top: snow-roof}
  - {type: box, centre_m: [-92, -52], size_m: [9, 2.5, 1.8], yaw_deg: 0, material: snow-berm, top: snow-roof}
  - {type: box, centre_m: [-70, -52], size_m: [9, 2.5, 1.8], yaw_deg: 90, material: snow-berm, top: snow-roof}
  - {type: box, centre_m: [-70, -28], size_m: [3.0, 2.0, 1.8], yaw_deg: 0, material: metal-teal, top: snow-roof, front: sign-snow}
  - {type: panel, centre_m: [-86, -40], width_m: 2.4, height_m: 1.2, base_m: 1.0, facing_deg: 0, material: sign-snow, post: steel}
  - {type: box, centre_m: [-68.41, -36.89], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-68.41, -36.89], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 105, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-71.51, -31.51], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-71.51, -31.51], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 135, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-76.89, -28.41], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-76.89, -28.41], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 165, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-83.11, -28.41], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-83.11, -28.41], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 195, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-88.49, -31.51], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-88.49, -31.51], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 225, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-91.59, -36.89], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-91.59, -36.89], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 255, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-91.59, -43.11], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-91.59, -43.11], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 285, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-88.49, -48.49], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-88.49, -48.49], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 315, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-83.11, -51.59], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-83.11, -51.59], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 345, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-76.89, -51.59], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-76.89, -51.59], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 15, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-71.51, -48.49], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-71.51, -48.49], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 45, material: flag-blue, two_sided: true}
  - {type: box, centre_m: [-68.41, -43.11], size_m: [0.04, 0.04, 2.0], yaw_deg: 0, material: bamboo}
  - {type: panel, centre_m: [-68.41, -43.11], width_m: 0.4, height_m: 0.3, base_m: 1.6, facing_deg: 75, material: flag-blue, two_sided: true}
  # route-dome-trench (-40, -40): blue flags, route sign
  - {type: flag_line, from_m: [-37, -22], to_m: [-37, -58], spacing_m: 5, material: flag-blue, pole: bamboo}
  - {type: flag_line, from_m: [-43, -22], to_m: [-43, -58], spacing_m: 5, material: flag-blue, pole: bamboo}
  - {type: panel, centre_m: [-32, -36], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 180, material: sign-route-d, post: steel}
  - {type: cylinder, centre_m: [-52, -50], radius_m: 0.8, height_m: 1.2, sides: 12, material: rubber-black, top: snow-roof}
  # route-dome-garage (0, -40): yellow flags, route sign
  - {type: flag_line, from_m: [3, -22], to_m: [3, -58], spacing_m: 5, material: flag-yellow, pole: bamboo}
  - {type: flag_line, from_m: [-3, -22], to_m: [-3, -58], spacing_m: 5, material: flag-yellow, pole: bamboo}
  - {type: panel, centre_m: [8, -44], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 180, material: sign-route-e, post: steel}
  - {type: box, centre_m: [-12, -30], size_m: [6, 2.0, 1.3], yaw_deg: 60, material: snow-berm, top: snow-roof}
  # garage-apron (40, -40): parked vehicles, snowmobiles, sled
  - {type: box, centre_m: [30, -28], size_m: [4.6, 2.5, 1.3], yaw_deg: 0, material: vehicle-red, top: steel, base_m: 0.5, solid: true}
  - {type: box, centre_m: [30.0, -29.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 0, material: rubber-black}
  - {type: box, centre_m: [30.0, -27.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 0, material: rubber-black}
  - {type: box, centre_m: [30.9, -28.0], size_m: [1.8, 2.3, 1.0], yaw_deg: 0, material: window-dark, top: vehicle-red, base_m: 1.8}
  - {type: box, centre_m: [30, -52], size_m: [4.6, 2.5, 1.3], yaw_deg: 180, material: vehicle-red, top: steel, base_m: 0.5, solid: true}
  - {type: box, centre_m: [30.0, -51.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 180, material: rubber-black}
  - {type: box, centre_m: [30.0, -53.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 180, material: rubber-black}
  - {type: box, centre_m: [29.1, -52.0], size_m: [1.8, 2.3, 1.0], yaw_deg: 180, material: window-dark, top: vehicle-red, base_m: 1.8}
  - {type: box, centre_m: [50, -26], size_m: [2.8, 1.1, 1.0], yaw_deg: 0, material: snowmobile, top: rubber-black}
  - {type: box, centre_m: [50, -29], size_m: [2.8, 1.1, 1.0], yaw_deg: 0, material: snowmobile, top: rubber-black}
  - {type: box, centre_m: [50, -32], size_m: [2.8, 1.1, 1.0], yaw_deg: 0, material: snowmobile, top: rubber-black}
  - {type: pad, centre_m: [50, -52], size_m: [4, 2], yaw_deg: 0, material: plywood-dark}
  - {type: box, centre_m: [50, -52], size_m: [3.8, 1.8, 0.5], yaw_deg: 0, material: plywood-dark, top: canvas-khaki, base_m: 0.3}
  - {type: panel, centre_m: [56, -36], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 180, material: sign-garage, post: steel}
  # garage building (80, -40): two bays, 24 x 12 m; the rooms are the places
  - {type: box, centre_m: [80, -40], size_m: [24.2, 12.2, 5.0], yaw_deg: 0, material: metal-silver, top: snow-roof, back: sign-garage, solid: false}
  # garage-west-bay (74, -40): workshop; 1 ft grid at (73.4, -40.5)
  - {type: room, centre_m: [74, -40], size_m: [11.6, 11.6, 4.6], material: garage-wall, left: pegboard, right: shelves, back: garage-wall-2, floor: concrete, ceiling: garage-ceiling}
  - {type: panel, centre_m: [70.0, -45.75], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 90, material: iphoto-baboon}
  - {type: panel, centre_m: [73.0, -45.75], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 90, material: iphoto-starry-night}
  - {type: panel, centre_m: [76.0, -45.75], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 90, material: iphoto-graf1}
  - {type: panel, centre_m: [78.5, -45.75], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 90, material: iphoto-leuvena}
  - {type: panel, centre_m: [68.24, -44], width_m: 1.6, height_m: 1.0, base_m: 1.5, facing_deg: 0, material: sign-ws1}
  - {type: panel, centre_m: [68.24, -41], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 0, material: iphoto-building}
  - {type: panel, centre_m: [68.24, -38], width_m: 1.6, height_m: 1.0, base_m: 1.5, facing_deg: 0, material: sign-ws3}
  - {type: panel, centre_m: [68.24, -35.5], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 0, material: iphoto-messi5}
  - {type: panel, centre_m: [79.76, -44], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 180, material: iphoto-fruits}
  - {type: panel, centre_m: [79.76, -41], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 180, material: sign-ws4}
  - {type: panel, centre_m: [79.76, -38], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 180, material: iphoto-home}
  - {type: panel, centre_m: [79.76, -35.5], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 180, material: iphoto-butterfly}
  - {type: box, centre_m: [70.5, -35.2], size_m: [3.0, 0.8, 0.9], yaw_deg: 0, material: bench-wood, top: bench-wood}
  - {type: box, centre_m: [78.6, -35.0], size_m: [1.2, 0.6, 1.1], yaw_deg: 0, material: toolchest-red, top: steel-i}
  - {type: pad, centre_m: [74, -40], size_m: [6, 0.15], yaw_deg: 0, material: floor-paint}
  # garage-east-bay (86, -40): track shop; 3 ft grid at (84.2, -41.4)
  - {type: room, centre_m: [86, -40], size_m: [11.6, 11.6, 4.6], material: garage-wall-2, left: shelves-blue, right: pegboard-green, front: garage-wall, floor: concrete, ceiling: garage-ceiling}
  - {type: panel, centre_m: [82.0, -34.25], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 270, material: iphoto-aero3}
  - {type: panel, centre_m: [85.0, -34.25], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 270, material: iphoto-board}
  - {type: panel, centre_m: [88.0, -34.25], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 270, material: iphoto-smarties}
  - {type: panel, centre_m: [90.5, -34.25], width_m: 1.4, height_m: 1.05, base_m: 2.9, facing_deg: 270, material: iphoto-stuff}
  - {type: panel, centre_m: [91.76, -44], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 180, material: iphoto-box-in-scene}
  - {type: panel, centre_m: [91.76, -41], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 180, material: sign-ws2}
  - {type: panel, centre_m: [91.76, -38], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 180, material: iphoto-orange}
  - {type: panel, centre_m: [91.76, -35.5], width_m: 1.6, height_m: 1.2, base_m: 1.5, facing_deg: 180, material: sign-ws5}
  - {type: panel, centre_m: [80.24, -44], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 0, material: iphoto-squirrel-cls}
  - {type: panel, centre_m: [80.24, -41], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 0, material: iphoto-sudoku}
  - {type: panel, centre_m: [80.24, -38], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 0, material: iphoto-cards}
  - {type: panel, centre_m: [80.24, -35.5], width_m: 1.6, height_m: 1.2, base_m: 1.6, facing_deg: 0, material: iphoto-pic1}
  - {type: box, centre_m: [88.5, -45.0], size_m: [4.4, 1.6, 1.5], yaw_deg: 0, material: vehicle-red-i, top: steel-i}
  - {type: box, centre_m: [83.0, -45.0], size_m: [1.0, 1.0, 1.0], yaw_deg: 20, material: checker-i, top: steel-i}
  # science-trench (-80, -80): hut over the trench entrance, targets
  - {type: box, centre_m: [-90, -70], size_m: [5, 3.5, 2.6], yaw_deg: 0, material: plywood, top: snow-roof, front: sign-science}
  - {type: box, centre_m: [-70, -92], size_m: [12, 3, 1.0], yaw_deg: 0, material: snow-berm, top: snow-roof}
  - {type: box, centre_m: [-70, -70], size_m: [1.2, 1.2, 1.2], yaw_deg: 30, material: checker-i, top: snow-roof}
  - {type: box, centre_m: [-92, -92], size_m: [3, 2.4, 1.4], yaw_deg: 15, material: metal-teal, top: snow-roof}
  # drill-trench (-40, -80): restricted covered trench, barriers
  - {type: box, centre_m: [-50, -70], size_m: [10, 4, 1.6], yaw_deg: 0, material: plywood-dark, top: snow-roof, front: sign-drill}
  - {type: panel, centre_m: [-56, -64], width_m: 1.6, height_m: 0.6, base_m: 0.4, facing_deg: 90, material: barrier}
  - {type: panel, centre_m: [-50, -64], width_m: 1.6, height_m: 0.6, base_m: 0.4, facing_deg: 90, material: barrier}
  - {type: panel, centre_m: [-44, -64], width_m: 1.6, height_m: 0.6, base_m: 0.4, facing_deg: 90, material: barrier}
  - {type: panel, centre_m: [-28, -70], width_m: 2.4, height_m: 1.2, base_m: 1.0, facing_deg: 180, material: sign-drill, post: steel}
  - {type: mast, centre_m: [-28, -92], height_m: 8.0, width_m: 0.3, material: steel}
  - {type: box, centre_m: [-52, -92], size_m: [6, 3, 3.2], yaw_deg: 0, material: metal-orange, top: snow-roof}
  - {type: flag_line, from_m: [-58, -60.5], to_m: [-22, -60.5], spacing_m: 6, material: flag-orange, pole: bamboo}
  # snow-patio (0, -80): the open-snow grid place (1 ft grid at (-0.6, -80.5)); boards all round
  - {type: panel, centre_m: [4.62, -78.09], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 202.5, material: photo-baboon}
  - {type: panel, centre_m: [1.91, -75.38], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 247.5, material: sign-patio}
  - {type: panel, centre_m: [-1.91, -75.38], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 292.5, material: photo-leuvena}
  - {type: panel, centre_m: [-4.62, -78.09], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 337.5, material: photo-graf1}
  - {type: panel, centre_m: [-4.62, -81.91], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 22.5, material: photo-starry-night}
  - {type: panel, centre_m: [-1.91, -84.62], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 67.5, material: photo-messi5}
  - {type: panel, centre_m: [1.91, -84.62], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 112.5, material: photo-fruits}
  - {type: panel, centre_m: [4.62, -81.91], width_m: 2.4, height_m: 1.6, base_m: 0.3, facing_deg: 157.5, material: photo-home}
  - {type: box, centre_m: [-12, -92], size_m: [3, 0.6, 0.5], yaw_deg: 0, material: bench-wood, top: bench-wood}
  - {type: box, centre_m: [12, -68], size_m: [3, 0.6, 0.5], yaw_deg: 0, material: bench-wood, top: bench-wood}
  - {type: cylinder, centre_m: [12, -92], radius_m: 0.4, height_m: 0.9, sides: 12, material: rubber-black, top: steel}
  # route-garage-fuel (40, -80): orange flags, route sign
  - {type: flag_line, from_m: [22, -77], to_m: [58, -77], spacing_m: 5, material: flag-orange, pole: bamboo}
  - {type: flag_line, from_m: [22, -83], to_m: [58, -83], spacing_m: 5, material: flag-orange, pole: bamboo}
  - {type: panel, centre_m: [44, -72], width_m: 2.0, height_m: 1.0, base_m: 1.0, facing_deg: 270, material: sign-route-f, post: steel}
  - {type: box, centre_m: [30, -94], size_m: [4.6, 2.5, 1.3], yaw_deg: 90, material: vehicle-yellow, top: steel, base_m: 0.5, solid: true}
  - {type: box, centre_m: [31.0, -94.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 90, material: rubber-black}
  - {type: box, centre_m: [29.0, -94.0], size_m: [4.8, 0.5, 0.6], yaw_deg: 90, material: rubber-black}
  - {type: box, centre_m: [30.0, -93.1], size_m: [1.8, 2.3, 1.0], yaw_deg: 90, material: window-dark, top: vehicle-yellow, base_m: 1.8}
  # fuel-station (80, -80): bladders, drum racks, pump hut
  - {type: box, centre_m: [70, -92], size_m: [7, 4, 1.1], yaw_deg: 0, material: rubber-black, top: rubber-black}
  - {type: box, centre_m: [90, -92], size_m: [7, 4, 1.1], yaw_deg: 0, material: rubber-black, top: rubber-black}
  - {type: drum_rack, centre_m: [68, -68], rows: 3, cols: 6, yaw_deg: 0, levels: 2, material: drum-blue, top: drum-top}
  - {type: drum_rack, centre_m: [92, -68], rows: 2, cols: 5, yaw_deg: 0, levels: 1, material: drum-red, top: drum-top}
  - {type: box, centre_m: [86, -76], size_m: [2.5, 2.0, 2.2], yaw_deg: 0, material: canvas-yellow, top: snow-roof, front: sign-fuel, left: sign-fuel}
  - {type: panel, centre_m: [72, -80], width_m: 2.4, height_m: 1.2, base_m: 1.0, facing_deg: 0, material: sign-fuel, post: steel}
  - {type: box, centre_m: [82, -92], size_m: [0.3, 6, 0.3], yaw_deg: 0, material: steel}

places:
  - {id: 1, name: runway-west, tags: [runway], rect_m: [-100, 60, -60, 100]}
  - {id: 2, name: runway-centre, tags: [runway], rect_m: [-60, 60, -20, 100]}
  - {id: 3, name: runway-east, tags: [runway], rect_m: [-20, 60, 20, 100]}
  - {id: 4, name: cargo-line, tags: [cargo], rect_m: [20, 60, 60, 100]}
  - {id: 5, name: met-station, tags: [science], rect_m: [60, 60, 100, 100]}
  - {id: 6, name: route-runway-tents, tags: [route], rect_m: [-100, 20, -60, 60]}
  - {id: 7, name: unload-station, tags: [unload], rect_m: [-60, 20, -20, 60]}
  - {id: 8, name: route-runway-dome, tags: [route], rect_m: [-20, 20, 20, 60]}
  - {id: 9, name: container-row, tags: [stores], rect_m: [20, 20, 60, 60]}
  - {id: 10, name: comms-masts, tags: [comms], rect_m: [60, 20, 100, 60]}
  - {id: 11, name: tent-city, tags: [restricted, accommodation], rect_m: [-100, -20, -60, 20]}
  - {id: 12, name: route-tents-dome, tags: [route], rect_m: [-60, -20, -20, 20]}
  - {id: 13, name: main-dome, tags: [main-dome, shelter], rect_m: [-20, -20, 20, 20]}
  - {id: 14, name: mess-hall, tags: [shelter], rect_m: [20, -20, 60, 20]}
  - {id: 15, name: generator-shed, tags: [power], rect_m: [60, -20, 100, 20]}
  - {id: 16, name: snow-gathering, tags: [restricted], rect_m: [-100, -60, -60, -20]}
  - {id: 17, name: route-dome-trench, tags: [route], rect_m: [-60, -60, -20, -20]}
  - {id: 18, name: route-dome-garage, tags: [route], rect_m: [-20, -60, 20, -20]}
  - {id: 19, name: garage-apron, tags: [garage, parking], rect_m: [20, -60, 60, -20]}
  - {id: 20, name: garage-west-bay, tags: [garage, indoor], rect_m: [68.3, -45.7, 79.7, -34.3], centroid_m: [74, -40], indoor: true,
     grids: [{name: garage-1ft, origin_m: [73.4, -40.5], spacing_m: 0.3048, rows: 4, cols: 5, headings: 8}]}
  - {id: 21, name: garage-east-bay, tags: [garage, indoor], rect_m: [80.3, -45.7, 91.7, -34.3], centroid_m: [86, -40], indoor: true,
     grids: [{name: garage-3ft, origin_m: [84.2, -41.4], spacing_m: 0.9144, rows: 4, cols: 5, headings: 8}]}
  - {id: 22, name: science-trench, tags: [science], rect_m: [-100, -100, -60, -60]}
  - {id: 23, name: drill-trench, tags: [restricted, science], rect_m: [-60, -100, -20, -60]}
  - {id: 24, name: snow-patio, tags: [open-snow], rect_m: [-20, -100, 20, -60],
     grids: [{name: patio-1ft, origin_m: [-0.6, -80.5], spacing_m: 0.3048, rows: 4, cols: 5, headings: 8}]}
  - {id: 25, name: route-garage-fuel, tags: [route], rect_m: [20, -100, 60, -60]}
  - {id: 26, name: fuel-station, tags: [fuel], rect_m: [60, -100, 100, -60]}

# Adjacency: places that touch along a route (a cell side), plus the door
# between the two garage bays.
edges: [[1, 2], [2, 3], [3, 4], [4, 5], [1, 6], [6, 11], [2, 7], [7, 12], [3, 8], [8, 13], [4, 9], [8, 9], [9, 14], [5, 10], [10, 15], [11, 12], [12, 13], [13, 14], [14, 15], [11, 16], [12, 17], [16, 17], [17, 23], [16, 22], [22, 23], [13, 18], [18, 19], [19, 20], [20, 21], [14, 19], [18, 24], [23, 24], [24, 25], [19, 25], [25, 26]]

# Named drives for `camploc sim drive --route-name`, in the style of Table 4.4;
# '*' before a place marks a kidnapping (a teleport there).
routes:
  supply-run: [main-dome, route-dome-garage, garage-apron, garage-west-bay, garage-east-bay, garage-west-bay, garage-apron, route-garage-fuel, fuel-station, route-garage-fuel, snow-patio, route-dome-garage, main-dome]
  camp-tour: [runway-centre, unload-station, route-tents-dome, main-dome, route-runway-dome, container-row, mess-hall, generator-shed, comms-masts, met-station, cargo-line, runway-east, route-runway-dome, main-dome, route-dome-garage, snow-patio, drill-trench, route-dome-trench, snow-gathering, tent-city, route-runway-tents, runway-west]
  kidnap: [main-dome, route-dome-garage, garage-apron, '*tent-city', route-tents-dome, main-dome]
  short: [main-dome, route-dome-garage, snow-patio]
