#!/usr/bin/env python3
# Writes config/sites/sample-camp.scene.yaml, the sample camp's scene file.
# The YAML is the committed source of truth; this script is how it was laid
# out (structures placed by loops over the camp's 40 m cells), kept so the
# camp can be re-laid consistently. Run from anywhere:
#   python3 tools/sim/make_sample_camp.py
import math
import os
out = []
def w(s=""): out.append(s)

w("# The sample camp: a synthetic polar camp in the spirit of the NorthGRIP camp,")
w("# for the camp simulator (camploc sim ...; see docs/simulator.md).")
w("#")
w("# Site frame: x east, y north, metres, origin at the geodetic origin. The camp")
w("# is laid out on 40 m cells (cell centres at multiples of 40 m); each place")
w("# is one cell (the garage bays are the two rooms of the garage building),")
w("# and routes run between cell centres, so structures stay off the centre")
w("# lines. Colours are [r, g, b]. Photographs come from Debian's opencv-doc")
w("# examples (or $CAMPLOC_SIM_PHOTOS).")
w("site:")
w("  name: sample-camp")
w("  origin: {latitude_deg: 75.10, longitude_deg: -42.32, height_m: 2900}")
w("ground: {colour: [244, 246, 250], ripple_amplitude: 1.0, ripple_wavelength_m: 1.6, ripple_direction_deg: 35}")
w()
w("materials:")
mats = {}
mats_lines = []
def mat(name, **kv):
    parts = []
    for k, v in kv.items():
        if isinstance(v, str):
            parts.append(f"{k}: {v}" if k == "texture" or k=="photo" else f'{k}: "{v}"')
        elif isinstance(v, bool):
            parts.append(f"{k}: {'true' if v else 'false'}")
        elif isinstance(v, (list, tuple)):
            parts.append(f"{k}: [{', '.join(str(x) for x in v)}]")
        else:
            parts.append(f"{k}: {v}")
    w(f"  {name}: {{{', '.join(parts)}}}")
    mats[name] = 1

w("  # snow, canvas, metal")
mat("snow-berm", texture="snow", colour=[240, 243, 248], repeat_m=[4, 2])
mat("snow-roof", texture="snow", colour=[246, 248, 252], repeat_m=[4, 4], albedo=1.05)
for n, c in [("red", [185, 38, 32]), ("yellow", [232, 182, 36]), ("green", [58, 104, 62]),
             ("blue", [38, 78, 168]), ("orange", [236, 118, 28]), ("white", [222, 222, 212]),
             ("khaki", [150, 140, 96])]:
    mat(f"canvas-{n}", texture="canvas", colour=c, repeat_m=[3, 2])
for n, c in [("blue", [36, 72, 140]), ("red", [148, 38, 30]), ("green", [46, 108, 70]),
             ("orange", [218, 108, 28]), ("grey", [118, 124, 130]), ("teal", [30, 120, 124]),
             ("silver", [160, 162, 168]), ("brown", [110, 70, 40])]:
    mat(f"metal-{n}", texture="corrugated", colour=c, repeat_m=[2.4, 2.6], size_px=[256, 256])
mat("dome-panels", texture="panels", colour=[226, 228, 232], colour2=[96, 98, 110], repeat_m=[4, 3])
mat("rubber-black", texture="solid", colour=[28, 28, 32], repeat_m=[2, 2])
mat("pallet-wood", texture="wood", colour=[176, 132, 82], repeat_m=[1.2, 1.2])
mat("plywood", texture="wood", colour=[206, 168, 116], repeat_m=[2.4, 1.2], size_px=[512, 256])
mat("plywood-dark", texture="wood", colour=[140, 100, 62], repeat_m=[2.4, 1.2])
mat("bamboo", texture="solid", colour=[196, 166, 96], repeat_m=[0.1, 1])
mat("steel", texture="solid", colour=[96, 100, 108], repeat_m=[1, 1])
mat("mast-stripes", texture="stripes", colour=[210, 40, 30], colour2=[240, 240, 240], repeat_m=[0.3, 3], size_px=[64, 64])
mat("barrier", texture="stripes", colour=[236, 120, 20], colour2=[20, 20, 20], repeat_m=[1.6, 0.6], size_px=[128, 32])
mat("runway-marker", texture="stripes", colour=[240, 96, 20], colour2=[30, 30, 30], repeat_m=[1.2, 1.2], size_px=[64, 64])
mat("solar", texture="checker", colour=[30, 40, 90], colour2=[70, 90, 150], repeat_m=[1, 1], size_px=[64, 64])
mat("window-dark", texture="solid", colour=[40, 52, 64], repeat_m=[1, 1])
mat("drum-blue", texture="sign", colour=[32, 72, 160], colour2=[236, 236, 236], text="JP-8", size_px=[64, 128], repeat_m=[0.23, 0.88])
mat("drum-red", texture="sign", colour=[170, 36, 30], colour2=[236, 236, 236], text="AVGAS", size_px=[64, 128], repeat_m=[0.23, 0.88])
mat("drum-top", texture="solid", colour=[120, 124, 128], repeat_m=[0.6, 0.6])
mat("concrete", texture="concrete", colour=[150, 150, 146], repeat_m=[3, 3], interior=True)
mat("packed-snow", texture="snow", colour=[226, 228, 232], repeat_m=[6, 6])
mat("track-snow", texture="stripes", colour=[222, 224, 230], colour2=[236, 238, 242], repeat_m=[1.8, 1.8], size_px=[64, 64])
for n, c in [("red", [210, 30, 30]), ("green", [30, 150, 50]), ("black", [25, 25, 25]),
             ("blue", [30, 60, 200]), ("yellow", [240, 210, 30]), ("orange", [245, 120, 20]),
             ("white", [245, 245, 245]), ("purple", [120, 40, 150])]:
    mat(f"flag-{n}", texture="solid", colour=c, repeat_m=[0.45, 0.35])
w("  # signs (stencilled text gives keypoints)")
signs = {
 "sign-fuel": ("FUEL STATION|NO SMOKING|NO OPEN FLAME", [236, 200, 30], [20, 20, 20]),
 "sign-unload": ("UNLOAD STATION|CARGO ZONE", [30, 90, 170], [245, 245, 245]),
 "sign-dome": ("NGRIP|MAIN DOME|KITCHEN - LAB", [240, 240, 236], [170, 30, 30]),
 "sign-tents": ("RESTRICTED|TENT CITY|QUIET ZONE", [200, 30, 30], [250, 250, 250]),
 "sign-snow": ("RESTRICTED|CLEAN SNOW|NO VEHICLES", [30, 110, 200], [250, 250, 250]),
 "sign-drill": ("RESTRICTED|DRILL TRENCH|AUTHORIZED ONLY", [236, 120, 20], [20, 20, 20]),
 "sign-runway": ("SKIWAY 08/26|KEEP CLEAR", [245, 245, 245], [200, 40, 20]),
 "sign-runway-c": ("SKIWAY|TAXI HOLD", [240, 200, 30], [20, 20, 20]),
 "sign-runway-e": ("RWY 26|NGRIP SKIWAY", [250, 250, 250], [20, 20, 120]),
 "sign-garage": ("GARAGE|VEHICLE WORKSHOP", [90, 96, 104], [250, 220, 40]),
 "sign-met": ("MET STATION|DO NOT DISTURB", [250, 250, 250], [30, 120, 60]),
 "sign-comms": ("COMMS|IRIDIUM - VSAT", [40, 40, 48], [250, 250, 250]),
 "sign-mess": ("MESS HALL|WEATHERHAVEN 3", [30, 100, 60], [250, 240, 200]),
 "sign-gen": ("GENERATOR|HIGH VOLTAGE|400 V", [250, 220, 40], [200, 20, 20]),
 "sign-cargo": ("CARGO LINE|LC-130 PALLETS", [120, 60, 150], [250, 250, 250]),
 "sign-containers": ("STORES|CONTAINERS 1-4", [20, 120, 124], [250, 250, 250]),
 "sign-science": ("SCIENCE TRENCH|CORE STORAGE -25C", [250, 250, 250], [30, 30, 160]),
 "sign-patio": ("PATIO|SUN DECK|NGRIP 2900 M", [170, 120, 70], [250, 250, 250]),
 "sign-route-a": ("ROUTE A|RUNWAY - DOME", [25, 25, 25], [250, 250, 250]),
 "sign-route-b": ("ROUTE B|TENTS - DOME", [200, 30, 30], [250, 250, 250]),
 "sign-route-c": ("ROUTE C|RUNWAY - TENTS", [30, 150, 50], [250, 250, 250]),
 "sign-route-d": ("ROUTE D|DOME - TRENCH", [30, 60, 200], [250, 250, 250]),
 "sign-route-e": ("ROUTE E|DOME - GARAGE", [240, 210, 30], [20, 20, 20]),
 "sign-route-f": ("ROUTE F|GARAGE - FUEL", [245, 120, 20], [20, 20, 20]),
 "stencil-c1": ("NGRIP 01|MAX GROSS 24000 KG", [36, 72, 140], [240, 240, 240]),
 "stencil-c2": ("NGRIP 02|FOOD - KEEP FROZEN", [148, 38, 30], [240, 240, 240]),
 "stencil-c3": ("NGRIP 03|SPARE PARTS", [46, 108, 70], [240, 240, 240]),
 "stencil-c4": ("NGRIP 04|SCIENCE EQUIPMENT", [118, 124, 130], [240, 240, 240]),
 "stencil-c5": ("UNLOAD 05|THIS SIDE UP", [218, 108, 28], [20, 20, 20]),
 "stencil-c6": ("UNLOAD 06|FRAGILE", [218, 108, 28], [20, 20, 20]),
 "sign-ws1": ("WORKSHOP|BAY 1|EYE PROTECTION", [250, 250, 250], [20, 20, 120]),
 "sign-ws2": ("BAY 2|TRACK SHOP|LIFTING ZONE", [250, 220, 40], [20, 20, 20]),
 "sign-ws3": ("FIRE EXTINGUISHER|EXIT ->", [200, 30, 30], [250, 250, 250]),
 "sign-ws4": ("TORQUE 140 NM|CHECK HYDRAULICS|LOG ALL HOURS", [240, 240, 240], [30, 30, 30]),
 "sign-ws5": ("NO SMOKING|GLYCOL STORE", [250, 250, 250], [200, 30, 30]),
}
for n, (t, c, c2) in signs.items():
    interior = n.startswith("sign-ws")
    kv = dict(texture="sign", colour=c, colour2=c2, text=t, size_px=[512, 256])
    if interior: kv["interior"] = True
    mat(n, **kv)
w("  # photographs (posters, boards, crates)")
photos = ["baboon.jpg", "fruits.jpg", "starry_night.jpg", "building.jpg", "messi5.jpg", "graf1.png",
          "leuvenA.jpg", "home.jpg", "butterfly.jpg", "aero3.jpg", "HappyFish.jpg", "board.jpg",
          "box_in_scene.png", "stuff.jpg", "smarties.png", "orange.jpg", "apple.jpg", "squirrel_cls.jpg",
          "pic1.png", "notes.png", "sudoku.png", "cards.png", "blox.jpg", "basketball1.png",
          "imageTextN.png", "licenseplate_motion.jpg", "ela_original.jpg", "Blender_Suzanne1.jpg"]
for p in photos:
    stem = p.split(".")[0].lower().replace("_", "-")
    mat(f"photo-{stem}", texture="photo", photo=p, size_px=[384, 288], framed=True)
    mat(f"iphoto-{stem}", texture="photo", photo=p, size_px=[384, 288], framed=True, interior=True)
w("  # garage interior")
mat("pegboard", texture="pegboard", colour=[176, 150, 110], size_px=[1024, 384], repeat_m=[5.8, 2.2], interior=True)
mat("pegboard-green", texture="pegboard", colour=[90, 130, 96], size_px=[1024, 384], repeat_m=[5.8, 2.2], interior=True, seed=77)
mat("shelves", texture="shelves", colour=[200, 120, 30], size_px=[1024, 512], repeat_m=[5.8, 3.0], interior=True)
mat("shelves-blue", texture="shelves", colour=[40, 80, 170], size_px=[1024, 512], repeat_m=[5.8, 3.0], interior=True, seed=91)
mat("garage-wall", texture="corrugated", colour=[172, 176, 180], repeat_m=[2.0, 4.6], interior=True)
mat("garage-wall-2", texture="corrugated", colour=[196, 186, 150], repeat_m=[2.0, 4.6], interior=True)
mat("garage-ceiling", texture="wood", colour=[190, 170, 130], repeat_m=[2.4, 1.2], interior=True)
mat("floor-paint", texture="stripes", colour=[232, 200, 30], colour2=[30, 30, 30], repeat_m=[1.2, 0.15], size_px=[64, 16], interior=True)
mat("bench-wood", texture="wood", colour=[186, 140, 90], repeat_m=[1.5, 0.9], interior=True)
mat("toolchest-red", texture="sign", colour=[180, 30, 28], colour2=[230, 230, 230], text="SNAP|TOOLS", size_px=[256, 256], interior=True)
mat("vehicle-red-i", texture="sign", colour=[190, 36, 30], colour2=[250, 250, 250], text="PISTENBULLY|PB 330", size_px=[512, 256], interior=True)
mat("steel-i", texture="solid", colour=[96, 100, 108], repeat_m=[1, 1], interior=True)
mat("checker-i", texture="checker", colour=[20, 20, 20], colour2=[235, 235, 235], size_px=[256, 256], interior=True)
w("  # vehicles and aircraft")
mat("vehicle-red", texture="sign", colour=[190, 36, 30], colour2=[250, 250, 250], text="PISTENBULLY|PB 300", size_px=[512, 256])
mat("vehicle-yellow", texture="sign", colour=[236, 190, 30], colour2=[20, 20, 20], text="CAT 953|NGRIP", size_px=[512, 256])
mat("snowmobile", texture="sign", colour=[30, 30, 36], colour2=[240, 200, 30], text="SKI-DOO", size_px=[256, 128])
mat("aircraft", texture="stripes", colour=[200, 30, 30], colour2=[240, 240, 240], repeat_m=[6, 2.2], size_px=[64, 64])
mat("aircraft-side", texture="sign", colour=[240, 240, 240], colour2=[200, 30, 30], text="KENN BOREK|C-GKBO", size_px=[768, 128])
mat("windsock", texture="stripes", colour=[245, 110, 20], colour2=[245, 245, 245], repeat_m=[0.8, 0.6], size_px=[64, 64])
mat("danish-flag", texture="sign", colour=[200, 16, 46], colour2=[250, 250, 250], text="+", size_px=[128, 96])
w()

S = []  # structures
def s(line): S.append("  - " + line)

def flags(x0, y0, x1, y1, colour, spacing=6):
    s(f"{{type: flag_line, from_m: [{x0}, {y0}], to_m: [{x1}, {y1}], spacing_m: {spacing}, material: flag-{colour}, pole: bamboo}}")
def sign(x, y, facing, m, w_=2.0, h=1.0, base=1.0):
    s(f"{{type: panel, centre_m: [{x}, {y}], width_m: {w_}, height_m: {h}, base_m: {base}, facing_deg: {facing}, material: {m}, post: steel}}")
def panel(x, y, facing, m, w_=2.0, h=1.5, base=0.0, two=False):
    s(f"{{type: panel, centre_m: [{x}, {y}], width_m: {w_}, height_m: {h}, base_m: {base}, facing_deg: {facing}, material: {m}" + (", two_sided: true" if two else "") + "}")
def box(x, y, sx, sy, sz, m, yaw=0, top=None, front=None, back=None, left=None, right=None, base=None, solid=None):
    t = f"{{type: box, centre_m: [{x}, {y}], size_m: [{sx}, {sy}, {sz}], yaw_deg: {yaw}, material: {m}"
    for k, v in [("top", top), ("front", front), ("back", back), ("left", left), ("right", right)]:
        if v: t += f", {k}: {v}"
    if base is not None: t += f", base_m: {base}"
    if solid is not None: t += f", solid: {'true' if solid else 'false'}"
    s(t + "}")
def container(x, y, yaw, m, stencil):
    box(x, y, 6.06, 2.44, 2.59, m, yaw, top="snow-roof", left=stencil, right=stencil)
def tent(x, y, sx, sy, wall, ridge, m, yaw=0, roof=None):
    t = f"{{type: tent, centre_m: [{x}, {y}], size_m: [{sx}, {sy}, {wall}], ridge_m: {ridge}, yaw_deg: {yaw}, material: {m}"
    if roof: t += f", roof: {roof}"
    s(t + "}")
def berm(x, y, sx, sy, h, yaw=0):
    box(x, y, sx, sy, h, "snow-berm", yaw, top="snow-roof")
def pad(x, y, sx, sy, m, yaw=0):
    s(f"{{type: pad, centre_m: [{x}, {y}], size_m: [{sx}, {sy}], yaw_deg: {yaw}, material: {m}}}")
def drums(x, y, rows, cols, m, yaw=0, levels=1):
    s(f"{{type: drum_rack, centre_m: [{x}, {y}], rows: {rows}, cols: {cols}, yaw_deg: {yaw}, levels: {levels}, material: {m}, top: drum-top}}")
def cyl(x, y, r, h, m, top=None, sides=12):
    t = f"{{type: cylinder, centre_m: [{x}, {y}], radius_m: {r}, height_m: {h}, sides: {sides}, material: {m}"
    if top: t += f", top: {top}"
    s(t + "}")
def mast(x, y, h, m="mast-stripes", wd=0.4):
    s(f"{{type: mast, centre_m: [{x}, {y}], height_m: {h}, width_m: {wd}, material: {m}}}")
def vehicle(x, y, yaw, m, cab="window-dark"):
    box(x, y, 4.6, 2.5, 1.3, m, yaw, top="steel", base=0.5, solid=True)
    # tracks
    c, sn = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    for side in (-1, 1):
        box(round(x - side * 1.0 * sn, 2), round(y + side * 1.0 * c, 2), 4.8, 0.5, 0.6, "rubber-black", yaw)
    box(round(x + 0.9 * c, 2), round(y + 0.9 * sn, 2), 1.8, 2.3, 1.0, cab, yaw, top=m, base=1.8)

def comment(t): S.append("  # " + t)

# ---- row y = 80: runway edge ----
comment("runway-west (-80, 80): windsock, markers, berm")
mast(-90, 90, 6.0)
box(-89.2, 90, 1.6, 0.5, 0.5, "windsock", 0, base=5.2)
for x in range(-98, -60, 8):
    panel(x, 97, 270, "runway-marker", 1.2, 1.2, 0.0, True)
berm(-70, 66, 10, 3, 2.0, 10)
cyl(-92, 68, 1.2, 1.6, "rubber-black", top="snow-roof")
sign(-74, 74, 200, "sign-runway")
comment("runway-centre (-40, 80): a parked Twin Otter")
box(-38, 90, 12.0, 1.8, 1.8, "aircraft", 0, top="aircraft", left="aircraft-side", right="aircraft-side", base=0.6, solid=True)
box(-37, 90, 2.2, 17.0, 0.3, "aircraft", 0, top="aircraft", base=2.3, solid=False)
box(-44, 90, 1.2, 0.2, 2.4, "aircraft", 0, base=2.2, solid=False)
for x in range(-58, -20, 8):
    panel(x, 98, 270, "runway-marker", 1.2, 1.2, 0.0, True)
sign(-52, 70, 150, "sign-runway-c")
drums(-26, 68, 2, 4, "drum-red", 20)
comment("runway-east (0, 80): threshold sign, lights, blue flags")
sign(6, 66, 270, "sign-runway-e", 3.0, 1.5)
for x in range(-16, 20, 8):
    cyl(x + 2, 96, 0.15, 1.2, "flag-blue", top="flag-white", sides=6)
flags(-18, 94, 18, 94, "blue", 6)
box(12, 70, 3, 2.4, 2.4, "metal-teal", 30, top="snow-roof", front="sign-runway")
comment("cargo-line (40, 80): pallets under tarps")
for i, (x, y) in enumerate([(26, 88), (34, 88), (46, 88), (54, 88), (28, 68), (52, 68)]):
    pad(x, y, 2.7, 2.2, "pallet-wood")
    box(x, y, 2.6, 2.0, 1.2 + 0.3 * (i % 3), ["canvas-blue", "canvas-green", "canvas-khaki"][i % 3], 0, top="snow-roof", base=0.15)
sign(40, 72, 270, "sign-cargo")
vehicle(30, 76, 0, "vehicle-yellow")
comment("met-station (80, 80): mast, instrument boxes, solar panels")
mast(90, 90, 12.0, "mast-stripes", 0.5)
box(70, 90, 2.0, 1.4, 1.6, "canvas-white", 0, top="snow-roof", front="sign-met")
for x in (68, 72, 76):
    panel(x, 68, 200, "solar", 1.8, 1.2, 0.6)
cyl(92, 70, 0.6, 2.0, "metal-silver", top="steel", sides=10)
box(86, 66, 1.0, 1.0, 2.2, "checker-i", 45)

# ---- row y = 40 ----
comment("route-runway-tents (-80, 40): green flags, route sign")
flags(-77, 22, -77, 58, "green", 5)
flags(-83, 22, -83, 58, "green", 5)
sign(-72, 44, 180, "sign-route-c")
berm(-92, 30, 6, 2.5, 1.5, 80)
comment("unload-station (-40, 40): containers, ramp, forklift")
container(-50, 52, 0, "metal-orange", "stencil-c5")
container(-50, 28, 0, "metal-orange", "stencil-c6")
pad(-30, 50, 8, 6, "plywood")
box(-30, 52, 4, 3, 0.6, "plywood-dark", 0, top="plywood")
vehicle(-28, 30, 90, "vehicle-yellow")
sign(-34, 40, 90, "sign-unload", 2.4, 1.2)
drums(-52, 40, 2, 2, "drum-blue", 0)
comment("route-runway-dome (0, 40): black flags, route sign")
flags(3, 22, 3, 58, "black", 5)
flags(-3, 22, -3, 58, "black", 5)
sign(8, 46, 180, "sign-route-a")
cyl(-10, 30, 0.5, 3.0, "steel", sides=8)
comment("container-row (40, 40): four stores containers")
container(28, 52, 90, "metal-blue", "stencil-c1")
container(34, 52, 90, "metal-red", "stencil-c2")
container(46, 52, 90, "metal-green", "stencil-c3")
container(52, 52, 90, "metal-grey", "stencil-c4")
sign(40, 30, 90, "sign-containers")
berm(30, 28, 8, 2, 1.2, 0)
comment("comms-masts (80, 40): masts, hut, dish")
mast(70, 52, 15.0)
mast(90, 52, 15.0)
box(88, 28, 3.0, 2.4, 2.4, "metal-silver", 0, top="snow-roof", front="sign-comms")
cyl(72, 28, 1.4, 0.3, "canvas-white", top="canvas-white", sides=16)
box(72, 28, 0.3, 0.3, 1.6, "steel", 0)
flags(62, 46, 98, 46, "purple", 6)

# ---- row y = 0 ----
comment("tent-city (-80, 0): restricted; yellow and red sleeping tents")
for i, (x, y) in enumerate([(-94, 12), (-88, 12), (-82, 14), (-72, 12), (-66, 14), (-94, -12), (-86, -13), (-74, -12), (-67, -12)]):
    tent(x, y, 2.6, 2.2, 0.4, 1.6, "canvas-yellow" if i % 3 else "canvas-red", (i * 17) % 40 - 20)
sign(-76, 5, 270, "sign-tents")
flags(-98, 6, -62, 6, "red", 6)
comment("route-tents-dome (-40, 0): red flags, route sign")
flags(-58, 3, -22, 3, "red", 5)
flags(-58, -3, -22, -3, "red", 5)
sign(-44, 8, 270, "sign-route-b")
berm(-30, -12, 6, 2, 1.4, 15)
comment("main-dome (0, 0): the geodesic main dome, flagpole, sign")
s("{type: dome, centre_m: [10, 10], radius_m: 8, sides: 14, rows: 3, material: dome-panels, top: snow-roof, door: sign-dome}")
mast(-10, 10, 7.0, "steel", 0.08)
panel(-10, 10, 200, "danish-flag", 1.5, 1.0, 5.8, True)
sign(-8, -6, 90, "sign-dome")
box(12, -12, 4, 2.5, 2.2, "plywood", 0, top="snow-roof", front="photo-building")
comment("mess-hall (40, 0): Weatherhaven tent on a deck, stovepipe")
pad(42, 12, 18, 8, "plywood")
tent(42, 12, 16, 6, 2.2, 4.0, "canvas-green", 0, roof="canvas-green")
cyl(46, 15.5, 0.15, 5.0, "steel", sides=6)
sign(30, -6, 90, "sign-mess")
box(50, -12, 2.0, 2.0, 1.2, "plywood-dark", 0, top="snow-roof", front="photo-fruits")
comment("generator-shed (80, 0): shed, tank, exhaust")
box(90, 10, 5, 3.5, 2.8, "metal-brown", 0, top="snow-roof", front="sign-gen", back="sign-gen")
cyl(70, 12, 1.1, 2.2, "metal-green", top="steel", sides=12)
cyl(92, -8, 0.12, 4.0, "steel", sides=6)
box(88, -12, 2.0, 1.2, 1.4, "metal-orange", 0, top="snow-roof")
flags(62, -6, 98, -6, "yellow", 6)

# ---- row y = -40 ----
comment("snow-gathering (-80, -40): restricted clean-snow pit and melter")
for (x, y, yaw) in [(-92, -28, 0), (-92, -52, 0), (-70, -52, 90)]:
    berm(x, y, 9, 2.5, 1.8, yaw)
box(-70, -28, 3.0, 2.0, 1.8, "metal-teal", 0, top="snow-roof", front="sign-snow")
sign(-86, -40, 0, "sign-snow", 2.4, 1.2)
for a in range(0, 360, 30):
    x = -80 + 12 * math.cos(math.radians(a + 15)); y = -40 + 12 * math.sin(math.radians(a + 15))
    box(round(x, 2), round(y, 2), 0.04, 0.04, 2.0, "bamboo", 0)
    panel(round(x, 2), round(y, 2), (a + 105) % 360, "flag-blue", 0.4, 0.3, 1.6, True)
comment("route-dome-trench (-40, -40): blue flags, route sign")
flags(-37, -22, -37, -58, "blue", 5)
flags(-43, -22, -43, -58, "blue", 5)
sign(-32, -36, 180, "sign-route-d")
cyl(-52, -50, 0.8, 1.2, "rubber-black", top="snow-roof")
comment("route-dome-garage (0, -40): yellow flags, route sign")
flags(3, -22, 3, -58, "yellow", 5)
flags(-3, -22, -3, -58, "yellow", 5)
sign(8, -44, 180, "sign-route-e")
berm(-12, -30, 6, 2.0, 1.3, 60)
comment("garage-apron (40, -40): parked vehicles, snowmobiles, sled")
vehicle(30, -28, 0, "vehicle-red")
vehicle(30, -52, 180, "vehicle-red")
for i, y in enumerate([-26, -29, -32]):
    box(50, y, 2.8, 1.1, 1.0, "snowmobile", 0, top="rubber-black")
pad(50, -52, 4, 2, "plywood-dark")
box(50, -52, 3.8, 1.8, 0.5, "plywood-dark", 0, top="canvas-khaki", base=0.3)
sign(56, -36, 180, "sign-garage")
comment("garage building (80, -40): two bays, 24 x 12 m; the rooms are the places")
box(80, -40, 24.2, 12.2, 5.0, "metal-silver", 0, top="snow-roof", back="sign-garage", solid=False)
comment("garage-west-bay (74, -40): workshop; 1 ft grid at (73.4, -40.5)")
s("{type: room, centre_m: [74, -40], size_m: [11.6, 11.6, 4.6], material: garage-wall, left: pegboard, right: shelves, back: garage-wall-2, floor: concrete, ceiling: garage-ceiling}")
for i, (x, p) in enumerate([(70.0, "iphoto-baboon"), (73.0, "iphoto-starry-night"), (76.0, "iphoto-graf1"), (78.5, "iphoto-leuvena")]):
    panel(x, -45.75, 90, p, 1.4, 1.05, 2.9)
for i, (y, p) in enumerate([(-44, "sign-ws1"), (-41, "iphoto-building"), (-38, "sign-ws3"), (-35.5, "iphoto-messi5")]):
    panel(68.24, y, 0, p, 1.6, 1.0 if p.startswith("sign") else 1.2, 1.5)
for i, (y, p) in enumerate([(-44, "iphoto-fruits"), (-41, "sign-ws4"), (-38, "iphoto-home"), (-35.5, "iphoto-butterfly")]):
    panel(79.76, y, 180, p, 1.6, 1.2, 1.6)
box(70.5, -35.2, 3.0, 0.8, 0.9, "bench-wood", 0, top="bench-wood")
box(78.6, -35.0, 1.2, 0.6, 1.1, "toolchest-red", 0, top="steel-i")
pad(74, -40, 6, 0.15, "floor-paint")
comment("garage-east-bay (86, -40): track shop; 3 ft grid at (84.2, -41.4)")
s("{type: room, centre_m: [86, -40], size_m: [11.6, 11.6, 4.6], material: garage-wall-2, left: shelves-blue, right: pegboard-green, front: garage-wall, floor: concrete, ceiling: garage-ceiling}")
for i, (x, p) in enumerate([(82.0, "iphoto-aero3"), (85.0, "iphoto-board"), (88.0, "iphoto-smarties"), (90.5, "iphoto-stuff")]):
    panel(x, -34.25, 270, p, 1.4, 1.05, 2.9)
for i, (y, p) in enumerate([(-44, "iphoto-box-in-scene"), (-41, "sign-ws2"), (-38, "iphoto-orange"), (-35.5, "sign-ws5")]):
    panel(91.76, y, 180, p, 1.6, 1.2, 1.5)
for i, (y, p) in enumerate([(-44, "iphoto-squirrel-cls"), (-41, "iphoto-sudoku"), (-38, "iphoto-cards"), (-35.5, "iphoto-pic1")]):
    panel(80.24, y, 0, p, 1.6, 1.2, 1.6)
box(88.5, -45.0, 4.4, 1.6, 1.5, "vehicle-red-i", 0, top="steel-i")
box(83.0, -45.0, 1.0, 1.0, 1.0, "checker-i", 20, top="steel-i")

# ---- row y = -80 ----
comment("science-trench (-80, -80): hut over the trench entrance, targets")
box(-90, -70, 5, 3.5, 2.6, "plywood", 0, top="snow-roof", front="sign-science")
berm(-70, -92, 12, 3, 1.0, 0)
box(-70, -70, 1.2, 1.2, 1.2, "checker-i", 30, top="snow-roof")
box(-92, -92, 3, 2.4, 1.4, "metal-teal", 15, top="snow-roof")
comment("drill-trench (-40, -80): restricted covered trench, barriers")
box(-50, -70, 10, 4, 1.6, "plywood-dark", 0, top="snow-roof", front="sign-drill")
for x in (-56, -50, -44):
    panel(x, -64, 90, "barrier", 1.6, 0.6, 0.4)
sign(-28, -70, 180, "sign-drill", 2.4, 1.2)
mast(-28, -92, 8.0, "steel", 0.3)
box(-52, -92, 6, 3, 3.2, "metal-orange", 0, top="snow-roof")
flags(-58, -60.5, -22, -60.5, "orange", 6)
comment("snow-patio (0, -80): the open-snow grid place (1 ft grid at (-0.6, -80.5)); boards all round")
patio = ["photo-baboon", "sign-patio", "photo-leuvena", "photo-graf1", "photo-starry-night", "photo-messi5", "photo-fruits", "photo-home"]
for k in range(8):
    a = math.radians(22.5 + 45 * k)
    x = round(5.0 * math.cos(a), 2); y = round(-80 + 5.0 * math.sin(a), 2)
    panel(x, y, round((math.degrees(a) + 180) % 360, 1), patio[k], 2.4, 1.6, 0.3)
box(-12, -92, 3, 0.6, 0.5, "bench-wood", 0, top="bench-wood")
box(12, -68, 3, 0.6, 0.5, "bench-wood", 0, top="bench-wood")
cyl(12, -92, 0.4, 0.9, "rubber-black", top="steel")
comment("route-garage-fuel (40, -80): orange flags, route sign")
flags(22, -77, 58, -77, "orange", 5)
flags(22, -83, 58, -83, "orange", 5)
sign(44, -72, 270, "sign-route-f")
vehicle(30, -94, 90, "vehicle-yellow")
comment("fuel-station (80, -80): bladders, drum racks, pump hut")
for (x, y) in [(70, -92), (90, -92)]:
    box(x, y, 7, 4, 1.1, "rubber-black", 0, top="rubber-black")
drums(68, -68, 3, 6, "drum-blue", 0, 2)
drums(92, -68, 2, 5, "drum-red", 0, 1)
box(86, -76, 2.5, 2.0, 2.2, "canvas-yellow", 0, top="snow-roof", front="sign-fuel", left="sign-fuel")
sign(72, -80, 0, "sign-fuel", 2.4, 1.2)
box(82, -92, 0.3, 6, 0.3, "steel", 0)

# Snow fences: every outdoor place is ringed by drift fences of its own
# colours 18 m from its centre, with 5 m gaps where the routes cross.
import colorsys
fence_cells = {1: (-2, 2), 2: (-1, 2), 3: (0, 2), 4: (1, 2), 5: (2, 2), 6: (-2, 1), 7: (-1, 1), 8: (0, 1),
               9: (1, 1), 10: (2, 1), 11: (-2, 0), 12: (-1, 0), 13: (0, 0), 14: (1, 0), 15: (2, 0),
               16: (-2, -1), 17: (-1, -1), 18: (0, -1), 19: (1, -1), 22: (-2, -2), 23: (-1, -2),
               24: (0, -2), 25: (1, -2), 26: (2, -2)}
order = [1, 14, 5, 18, 9, 22, 3, 16, 11, 24, 7, 26, 13, 2, 19, 6, 23, 10, 15, 4, 25, 8, 17, 12]
fence_lines = []
for k, pid in enumerate(order):
    h = k / len(order)
    sat = 0.85 if k % 2 == 0 else 0.6
    val = 0.85 if k % 3 else 0.6
    r, g, b = colorsys.hsv_to_rgb(h, sat, val)
    r2, g2, b2 = colorsys.hsv_to_rgb((h + 0.5) % 1.0, 0.5, 0.35 + 0.2 * (k % 2))
    c1 = [int(255 * r), int(255 * g), int(255 * b)]
    c2 = [int(255 * r2), int(255 * g2), int(255 * b2)]
    mats_lines.append(f"  fence-{pid}: {{texture: stripes, colour: [{c1[0]}, {c1[1]}, {c1[2]}], colour2: [{c2[0]}, {c2[1]}, {c2[2]}], repeat_m: [{1.0 + 0.25 * (k % 4)}, 2], size_px: [64, 32]}}")
    cx, cy = fence_cells[pid]
    X, Y = 40 * cx, 40 * cy
    R, gap, Hf = 18.0, 2.5, 2.0
    L = R - gap  # each half side runs from the gap to the corner
    mid = (R + gap) / 2
    for (px, py, facing, axis) in [(0, -R, 90, 'x'), (0, R, 270, 'x'), (-R, 0, 0, 'y'), (R, 0, 180, 'y')]:
        for sgn in (-1, 1):
            if axis == 'x':
                x, y = X + sgn * mid, Y + py
            else:
                x, y = X + px, Y + sgn * mid
            fence_lines.append(f"  - {{type: panel, centre_m: [{x}, {y}], width_m: {L}, height_m: {Hf}, base_m: 0, facing_deg: {facing}, material: fence-{pid}, two_sided: true}}")
out[out.index("  # photographs (posters, boards, crates)"):out.index("  # photographs (posters, boards, crates)")] = ["  # snow fences, one colour scheme per place"] + mats_lines
w("structures:")
w("  # snow fences around every outdoor place")
for line in fence_lines: w(line)
for line in S: w(line)
w()

# ---- places ----
P = []
def place(pid, name, tags, cell=None, rect=None, centroid=None, indoor=False, grids=None):
    if cell:
        cx, cy = cell
        rect = [40 * cx - 20, 40 * cy - 20, 40 * cx + 20, 40 * cy + 20]
    t = f"  - {{id: {pid}, name: {name}, tags: [{', '.join(tags)}], rect_m: [{', '.join(str(v) for v in rect)}]"
    if centroid: t += f", centroid_m: [{centroid[0]}, {centroid[1]}]"
    if indoor: t += ", indoor: true"
    if grids:
        t += ",\n     grids: [" + ", ".join(f"{{name: {g[0]}, origin_m: [{g[1]}, {g[2]}], spacing_m: {g[3]}, rows: 4, cols: 5, headings: 8}}" for g in grids) + "]"
    P.append(t + "}")
place(1, "runway-west", ["runway"], (-2, 2))
place(2, "runway-centre", ["runway"], (-1, 2))
place(3, "runway-east", ["runway"], (0, 2))
place(4, "cargo-line", ["cargo"], (1, 2))
place(5, "met-station", ["science"], (2, 2))
place(6, "route-runway-tents", ["route"], (-2, 1))
place(7, "unload-station", ["unload"], (-1, 1))
place(8, "route-runway-dome", ["route"], (0, 1))
place(9, "container-row", ["stores"], (1, 1))
place(10, "comms-masts", ["comms"], (2, 1))
place(11, "tent-city", ["restricted", "accommodation"], (-2, 0))
place(12, "route-tents-dome", ["route"], (-1, 0))
place(13, "main-dome", ["main-dome", "shelter"], (0, 0))
place(14, "mess-hall", ["shelter"], (1, 0))
place(15, "generator-shed", ["power"], (2, 0))
place(16, "snow-gathering", ["restricted"], (-2, -1))
place(17, "route-dome-trench", ["route"], (-1, -1))
place(18, "route-dome-garage", ["route"], (0, -1))
place(19, "garage-apron", ["garage", "parking"], (1, -1))
place(20, "garage-west-bay", ["garage", "indoor"], rect=[68.3, -45.7, 79.7, -34.3], centroid=[74, -40], indoor=True,
      grids=[("garage-1ft", 73.4, -40.5, 0.3048)])
place(21, "garage-east-bay", ["garage", "indoor"], rect=[80.3, -45.7, 91.7, -34.3], centroid=[86, -40], indoor=True,
      grids=[("garage-3ft", 84.2, -41.4, 0.9144)])
place(22, "science-trench", ["science"], (-2, -2))
place(23, "drill-trench", ["restricted", "science"], (-1, -2))
place(24, "snow-patio", ["open-snow"], (0, -2), grids=[("patio-1ft", -0.6, -80.5, 0.3048)])
place(25, "route-garage-fuel", ["route"], (1, -2))
place(26, "fuel-station", ["fuel"], (2, -2))
w("places:")
for p in P: w(p)
w()
E = [(1,2),(2,3),(3,4),(4,5),(1,6),(6,11),(2,7),(7,12),(3,8),(8,13),(4,9),(8,9),(9,14),(5,10),(10,15),
     (11,12),(12,13),(13,14),(14,15),(11,16),(12,17),(16,17),(17,23),(16,22),(22,23),(13,18),(18,19),
     (19,20),(20,21),(14,19),(18,24),(23,24),(24,25),(19,25),(25,26)]
w("# Adjacency: places that touch along a route (a cell side), plus the door")
w("# between the two garage bays.")
w("edges: [" + ", ".join(f"[{a}, {b}]" for a, b in E) + "]")
w()
w("# Named drives for `camploc sim drive --route-name`, in the style of Table 4.4;")
w("# '*' before a place marks a kidnapping (a teleport there).")
w("routes:")
w("  supply-run: [main-dome, route-dome-garage, garage-apron, garage-west-bay, garage-east-bay, garage-west-bay, garage-apron, route-garage-fuel, fuel-station, route-garage-fuel, snow-patio, route-dome-garage, main-dome]")
w("  camp-tour: [runway-centre, unload-station, route-tents-dome, main-dome, route-runway-dome, container-row, mess-hall, generator-shed, comms-masts, met-station, cargo-line, runway-east, route-runway-dome, main-dome, route-dome-garage, snow-patio, drill-trench, route-dome-trench, snow-gathering, tent-city, route-runway-tents, runway-west]")
w("  kidnap: [main-dome, route-dome-garage, garage-apron, '*tent-city', route-tents-dome, main-dome]")
w("  short: [main-dome, route-dome-garage, snow-patio]")
open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "sites", "sample-camp.scene.yaml"), "w").write("\n".join(out) + "\n")
print(len(S), "structures", len(mats), "materials")
