// Scene file loading: materials, structures (expanded into textured faces),
// places and edges. Every key is read through core's YamlMap so errors name
// file:line:col and key, and unknown keys are errors.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <camploc/core/pose.h>
#include <camploc/core/yaml.h>
#include <camploc/sim/random.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/textures.h>

namespace camploc::sim {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

Vector2d readVec2(const YamlValue& v, double lo, double hi) {
    const std::vector<YamlValue> items = v.items();
    if (items.size() != 2) {
        v.fail("a list of 2 numbers [x, y]");
    }
    return {items[0].asDouble(lo, hi), items[1].asDouble(lo, hi)};
}

Vector3d readVec3(const YamlValue& v, double lo, double hi) {
    const std::vector<YamlValue> items = v.items();
    if (items.size() != 3) {
        v.fail("a list of 3 numbers");
    }
    return {items[0].asDouble(lo, hi), items[1].asDouble(lo, hi), items[2].asDouble(lo, hi)};
}

// Colours are written RGB in the scene (as people name them), stored BGR.
cv::Scalar readColour(const YamlValue& v) {
    const std::vector<YamlValue> items = v.items();
    if (items.size() != 3) {
        v.fail("a colour [r, g, b] with values 0..255");
    }
    return {items[2].asDouble(0, 255), items[1].asDouble(0, 255), items[0].asDouble(0, 255)};
}

constexpr double kCoordLimitM = 100000.0;

struct Builder {
    Scene& scene;
    std::map<std::string, int, std::less<>> materialIndex;

    int material(const YamlValue& v) const {
        const std::string name = v.asNonEmptyString();
        auto it = materialIndex.find(name);
        if (it == materialIndex.end()) {
            v.failMessage(fmt::format("unknown material '{}' (define it under materials:)", name));
        }
        return it->second;
    }

    // A vertical rectangle over the segment p0 -> p1 between heights z0 and
    // z1. u runs p0 -> p1 and v downwards, so its normal v x u is the
    // direction p1 - p0 turned 90 degrees clockwise (it faces to the right of
    // p0 -> p1); a viewer it faces sees p0 on the left and the texture upright.
    void wall(const Vector2d& p0, const Vector2d& p1, double z0, double z1, int mat,
              bool twoSided = false) {
        Face f;
        const Vector2d d = p1 - p0;
        const double w = d.norm();
        if (w <= 1e-9 || z1 <= z0) {
            return;
        }
        f.originM = Vector3d(p0.x(), p0.y(), z1);
        f.uAxis = Vector3d(d.x() / w, d.y() / w, 0);
        f.vAxis = -Vector3d::UnitZ();
        f.widthM = w;
        f.heightM = z1 - z0;
        f.polygonM = {{0, 0}, {w, 0}, {w, z1 - z0}, {0, z1 - z0}};
        f.material = mat;
        f.twoSided = twoSided;
        scene.faces.push_back(f);
    }

    // A horizontal rectangle at height z; faces up when `up`, else down.
    void flat(const Vector2d& centre, double sx, double sy, double yawRad, double z, int mat,
              bool up, bool onGround) {
        Face f;
        const Vector3d ex(std::cos(yawRad), std::sin(yawRad), 0);
        const Vector3d ey(-std::sin(yawRad), std::cos(yawRad), 0);
        const Vector3d c(centre.x(), centre.y(), z);
        if (up) {  // v x u = (-ey) x ex = +z: seen from above like a map, +y at the top
            f.originM = c - 0.5 * sx * ex + 0.5 * sy * ey;
            f.uAxis = ex;
            f.vAxis = -ey;
        } else {  // v x u = ey x ex = -z
            f.originM = c - 0.5 * sx * ex - 0.5 * sy * ey;
            f.uAxis = ex;
            f.vAxis = ey;
        }
        f.widthM = sx;
        f.heightM = sy;
        f.polygonM = {{0, 0}, {sx, 0}, {sx, sy}, {0, sy}};
        f.material = mat;
        f.onGround = onGround;
        scene.faces.push_back(f);
    }

    // Corners of a rotated rectangle, counter-clockwise from (-x,-y).
    static std::array<Vector2d, 4> corners(const Vector2d& c, double sx, double sy, double yawRad) {
        const Vector2d ex(std::cos(yawRad), std::sin(yawRad));
        const Vector2d ey(-std::sin(yawRad), std::cos(yawRad));
        return {c - 0.5 * sx * ex - 0.5 * sy * ey, c + 0.5 * sx * ex - 0.5 * sy * ey,
                c + 0.5 * sx * ex + 0.5 * sy * ey, c - 0.5 * sx * ex + 0.5 * sy * ey};
    }

    // Outward-facing box sides. Corners are counter-clockwise, so the edge
    // k[i] -> k[i+1] faces outwards (to its right). Side 0 faces local -y
    // (right), 1 +x (front), 2 +y (left), 3 -x (back).
    void box(const Vector2d& c, double sx, double sy, double sz, double yawRad, double base,
             const std::array<int, 4>& sides, int top, bool solid) {
        const auto k = corners(c, sx, sy, yawRad);
        for (int i = 0; i < 4; ++i) {
            wall(k[i], k[(i + 1) % 4], base, base + sz, sides[i]);
        }
        if (top >= 0) {
            flat(c, sx, sy, yawRad, base + sz, top, true, false);
        }
        if (solid) {
            scene.footprints.push_back({c, 0.5 * sx, 0.5 * sy, yawRad});
        }
    }

    // A room seen from inside: walls face inwards (corners traversed clockwise).
    void room(const Vector2d& c, double sx, double sy, double sz, double yawRad,
              const std::array<int, 4>& walls, int floorMat, int ceilingMat) {
        const auto k = corners(c, sx, sy, yawRad);
        // Edge k[i] -> k[i+1] walked backwards faces into the room.
        for (int i = 0; i < 4; ++i) {
            wall(k[(i + 1) % 4], k[i], 0.0, sz, walls[i]);
        }
        flat(c, sx, sy, yawRad, 0.005, floorMat, true, true);
        flat(c, sx, sy, yawRad, sz, ceilingMat, false, false);
    }

    // A vertical prism with `sides` faces approximating a cylinder.
    void cylinder(const Vector2d& c, double radius, double z0, double z1, int sides, int mat,
                  int top, bool solid) {
        std::vector<Vector2d> ring;
        for (int i = 0; i < sides; ++i) {
            const double a = 2 * std::numbers::pi * i / sides;
            ring.push_back(c + radius * Vector2d(std::cos(a), std::sin(a)));
        }
        for (int i = 0; i < sides; ++i) {
            wall(ring[i], ring[(i + 1) % sides], z0, z1, mat);
        }
        if (top >= 0) {
            std::vector<Vector3d> cap;
            for (const Vector2d& p : ring) {
                cap.emplace_back(p.x(), p.y(), z1);
            }
            polygon3(cap, top);
        }
        if (solid) {
            scene.footprints.push_back({c, radius, radius, 0.0});
        }
    }

    // A general planar polygon given by 3-D corners (counter-clockwise seen
    // from the side it faces), textured by stretching over its bounding box.
    void polygon3(const std::vector<Vector3d>& pts, int mat) {
        Face f;
        // n faces the viewer for counter-clockwise corners; u along the first
        // edge and v = u x n give v x u = n. Texture rows should grow downwards,
        // so when v points up both axes flip (keeping v x u = n).
        const Vector3d n = (pts[1] - pts[0]).cross(pts[2] - pts[0]).normalized();
        Vector3d uu = (pts[1] - pts[0]).normalized();
        Vector3d vAxis = uu.cross(n);
        if (vAxis.z() > 1e-6) {
            vAxis = -vAxis;
            uu = -uu;
        }
        double minA = 1e300, minB = 1e300, maxA = -1e300, maxB = -1e300;
        for (const Vector3d& p : pts) {
            const double a = (p - pts[0]).dot(uu);
            const double b = (p - pts[0]).dot(vAxis);
            minA = std::min(minA, a);
            minB = std::min(minB, b);
            maxA = std::max(maxA, a);
            maxB = std::max(maxB, b);
        }
        f.originM = pts[0] + minA * uu + minB * vAxis;
        f.uAxis = uu;
        f.vAxis = vAxis;
        f.widthM = std::max(1e-6, maxA - minA);
        f.heightM = std::max(1e-6, maxB - minB);
        for (const Vector3d& p : pts) {
            f.polygonM.push_back({(p - f.originM).dot(uu), (p - f.originM).dot(vAxis)});
        }
        f.material = mat;
        scene.faces.push_back(f);
    }
};

TextureKind parseKind(const YamlValue& v) {
    return v.asEnum<TextureKind>({{"solid", TextureKind::kSolid},
                                  {"snow", TextureKind::kSnow},
                                  {"canvas", TextureKind::kCanvas},
                                  {"corrugated", TextureKind::kCorrugated},
                                  {"sign", TextureKind::kSign},
                                  {"stripes", TextureKind::kStripes},
                                  {"wood", TextureKind::kWood},
                                  {"concrete", TextureKind::kConcrete},
                                  {"pegboard", TextureKind::kPegboard},
                                  {"shelves", TextureKind::kShelves},
                                  {"panels", TextureKind::kPanels},
                                  {"checker", TextureKind::kChecker},
                                  {"photo", TextureKind::kPhoto}});
}

Material loadMaterial(const std::string& name, const YamlValue& value,
                      const std::filesystem::path& photoDir) {
    YamlMap m = value.asMap();
    TextureSpec spec;
    spec.kind = parseKind(m.required("texture"));
    spec.seed = stableHash(name);
    if (auto v = m.optional("colour")) {
        spec.colourBgr = readColour(*v);
    }
    if (auto v = m.optional("colour2")) {
        spec.colour2Bgr = readColour(*v);
    }
    if (auto v = m.optional("text")) {
        spec.text = v->asString();
    }
    if (auto v = m.optional("size_px")) {
        const Vector2d s = readVec2(*v, 2, 4096);
        spec.widthPx = static_cast<int>(s.x());
        spec.heightPx = static_cast<int>(s.y());
    }
    if (auto v = m.optional("seed")) {
        spec.seed = static_cast<std::uint64_t>(v->asInt(0, INT64_MAX));
    }
    if (auto v = m.optional("framed")) {
        spec.framed = v->asBool();
    }
    std::optional<YamlValue> photoValue = m.optional("photo");
    if (spec.kind == TextureKind::kPhoto) {
        if (!photoValue) {
            m.value().failMessage("a photo texture needs 'photo: <file>'");
        }
        spec.photo = photoDir / photoValue->asNonEmptyString();
        if (!std::filesystem::exists(spec.photo)) {
            photoValue->failMessage(
                fmt::format("photograph '{}' not found (photos come from $CAMPLOC_SIM_PHOTOS or "
                            "Debian's opencv-doc examples; tools/install-deps.sh installs it)",
                            spec.photo.string()));
        }
    } else if (photoValue) {
        photoValue->failMessage("'photo' is only for texture: photo");
    }
    Material mat;
    mat.name = name;
    if (auto v = m.optional("repeat_m")) {
        const Vector2d r = readVec2(*v, 0.01, 1000);
        mat.repeatUM = r.x();
        mat.repeatVM = r.y();
    } else {
        mat.stretch = true;
    }
    if (auto v = m.optional("interior")) {
        mat.interior = v->asBool();
    }
    if (auto v = m.optional("albedo")) {
        mat.albedo = v->asDouble(0.05, 2.0);
    }
    m.finish();
    cv::Mat level = makeTexture(spec);
    mat.levels.push_back(level);
    while (mat.levels.size() < 8 && level.cols >= 8 && level.rows >= 8) {
        cv::Mat next;
        cv::pyrDown(level, next);
        mat.levels.push_back(next);
        level = next;
    }
    return mat;
}

std::array<int, 4> readSides(YamlMap& m, const Builder& b, int fallback) {
    std::array<int, 4> sides{fallback, fallback, fallback, fallback};
    // Sides in local axes: 0 faces -y (right), 1 faces +x (front), 2 faces +y
    // (left), 3 faces -x (back).
    if (auto v = m.optional("front")) {
        sides[1] = b.material(*v);
    }
    if (auto v = m.optional("back")) {
        sides[3] = b.material(*v);
    }
    if (auto v = m.optional("left")) {
        sides[2] = b.material(*v);
    }
    if (auto v = m.optional("right")) {
        sides[0] = b.material(*v);
    }
    return sides;
}

void loadStructure(const YamlValue& value, Builder& b) {
    YamlMap m = value.asMap();
    const std::string type = m.required("type").asEnum<std::string>({{"box", "box"},
                                                                     {"room", "room"},
                                                                     {"panel", "panel"},
                                                                     {"pad", "pad"},
                                                                     {"cylinder", "cylinder"},
                                                                     {"drum_rack", "drum_rack"},
                                                                     {"flag_line", "flag_line"},
                                                                     {"tent", "tent"},
                                                                     {"dome", "dome"},
                                                                     {"mast", "mast"}});
    auto centre = [&] { return readVec2(m.required("centre_m"), -kCoordLimitM, kCoordLimitM); };
    auto yaw = [&] {
        auto v = m.optional("yaw_deg");
        return v ? degToRad(v->asDouble(-360, 360)) : 0.0;
    };
    auto optMaterial = [&](std::string_view key) {
        auto v = m.optional(key);
        return v ? b.material(*v) : -1;
    };
    if (type == "box") {
        const Vector2d c = centre();
        const Vector3d size = readVec3(m.required("size_m"), 0.01, 1000);
        const double y = yaw();
        const int mat = b.material(m.required("material"));
        const std::array<int, 4> sides = readSides(m, b, mat);
        const int top = optMaterial("top");
        double base = 0.0;
        if (auto v = m.optional("base_m")) {
            base = v->asDouble(-10, 1000);
        }
        // A solid box keeps survey cameras out; a building with a room inside
        // sets solid: false.
        bool solid = base < 1.0;
        if (auto v = m.optional("solid")) {
            solid = v->asBool();
        }
        m.finish();
        b.box(c, size.x(), size.y(), size.z(), y, base, sides, top, solid);
    } else if (type == "room") {
        const Vector2d c = centre();
        const Vector3d size = readVec3(m.required("size_m"), 0.5, 1000);
        const double y = yaw();
        const int mat = b.material(m.required("material"));
        const std::array<int, 4> walls = readSides(m, b, mat);
        const int floorMat = b.material(m.required("floor"));
        const int ceiling = b.material(m.required("ceiling"));
        m.finish();
        b.room(c, size.x(), size.y(), size.z(), y, walls, floorMat, ceiling);
    } else if (type == "panel") {
        // A vertical rectangle facing `facing_deg` (CCW from east), e.g. a sign.
        const Vector2d c = centre();
        const double w = m.required("width_m").asDouble(0.01, 1000);
        const double h = m.required("height_m").asDouble(0.01, 1000);
        const double facing = degToRad(m.required("facing_deg").asDouble(-720, 720));
        double base = 0.0;
        if (auto v = m.optional("base_m")) {
            base = v->asDouble(-10, 1000);
        }
        const int mat = b.material(m.required("material"));
        bool twoSided = false;
        if (auto v = m.optional("two_sided")) {
            twoSided = v->asBool();
        }
        const int post = optMaterial("post");
        m.finish();
        // The wall p0 -> p1 faces (p1 - p0) turned -90 degrees, so p1 - p0
        // points along facing + 90 degrees.
        const Vector2d along(std::cos(facing + std::numbers::pi / 2),
                             std::sin(facing + std::numbers::pi / 2));
        b.wall(c - 0.5 * w * along, c + 0.5 * w * along, base, base + h, mat, twoSided);
        if (post >= 0 && base > 0.0) {
            const Vector2d back = c - 0.06 * Vector2d(std::cos(facing), std::sin(facing));
            b.box(back - 0.4 * w * along, 0.08, 0.08, base + h, facing, 0.0,
                  {post, post, post, post}, -1, false);
            b.box(back + 0.4 * w * along, 0.08, 0.08, base + h, facing, 0.0,
                  {post, post, post, post}, -1, false);
        }
    } else if (type == "pad") {
        const Vector2d c = centre();
        const Vector2d size = readVec2(m.required("size_m"), 0.01, 10000);
        const double y = yaw();
        const int mat = b.material(m.required("material"));
        m.finish();
        b.flat(c, size.x(), size.y(), y, 0.01, mat, true, true);
    } else if (type == "cylinder") {
        const Vector2d c = centre();
        const double r = m.required("radius_m").asDouble(0.01, 100);
        const double h = m.required("height_m").asDouble(0.01, 1000);
        int sides = 10;
        if (auto v = m.optional("sides")) {
            sides = static_cast<int>(v->asInt(3, 64));
        }
        const int mat = b.material(m.required("material"));
        const int top = optMaterial("top");
        m.finish();
        b.cylinder(c, r, 0.0, h, sides, mat, top, true);
    } else if (type == "drum_rack") {
        // Rows of 200-litre drums (0.29 m radius, 0.88 m tall) on a pallet.
        const Vector2d c = centre();
        const int rows = static_cast<int>(m.required("rows").asInt(1, 20));
        const int cols = static_cast<int>(m.required("cols").asInt(1, 40));
        const double y = yaw();
        const int mat = b.material(m.required("material"));
        const int top = optMaterial("top");
        int levels = 1;
        if (auto v = m.optional("levels")) {
            levels = static_cast<int>(v->asInt(1, 3));
        }
        m.finish();
        const Vector2d ex(std::cos(y), std::sin(y));
        const Vector2d ey(-std::sin(y), std::cos(y));
        const double pitch = 0.62;
        for (int l = 0; l < levels; ++l) {
            for (int r = 0; r < rows; ++r) {
                for (int k = 0; k < cols; ++k) {
                    const Vector2d p = c + (k - 0.5 * (cols - 1)) * pitch * ex +
                                       (r - 0.5 * (rows - 1)) * pitch * ey;
                    b.cylinder(p, 0.29, l * 0.92, l * 0.92 + 0.88, 8, mat,
                               l == levels - 1 ? top : -1, false);
                }
            }
        }
        b.scene.footprints.push_back({c, 0.5 * cols * pitch, 0.5 * rows * pitch, y});
    } else if (type == "flag_line") {
        // Bamboo poles with small flags every spacing_m, as camps mark routes.
        const Vector2d from = readVec2(m.required("from_m"), -kCoordLimitM, kCoordLimitM);
        const Vector2d to = readVec2(m.required("to_m"), -kCoordLimitM, kCoordLimitM);
        const double spacing = m.required("spacing_m").asDouble(0.5, 1000);
        const int flag = b.material(m.required("material"));
        const int pole = b.material(m.required("pole"));
        m.finish();
        const Vector2d d = to - from;
        const int n = std::max(1, static_cast<int>(std::floor(d.norm() / spacing)));
        const Vector2d along = d.normalized();
        for (int i = 0; i <= n; ++i) {
            const Vector2d p = from + d * (static_cast<double>(i) / n);
            b.box(p, 0.04, 0.04, 2.0, 0.0, 0.0, {pole, pole, pole, pole}, -1, false);
            // Flag: a two-sided panel perpendicular to the route direction.
            b.wall(p, p + 0.45 * along, 1.6, 1.95, flag, true);
        }
    } else if (type == "tent") {
        // A box of wall_height with a gable roof rising to ridge_m along local x.
        const Vector2d c = centre();
        const Vector3d size = readVec3(m.required("size_m"), 0.1, 1000);
        const double ridge = m.required("ridge_m").asDouble(0.1, 1000);
        const double y = yaw();
        const int mat = b.material(m.required("material"));
        const int roof = optMaterial("roof");
        const std::array<int, 4> sides = readSides(m, b, mat);
        m.finish();
        b.box(c, size.x(), size.y(), size.z(), y, 0.0, sides, -1, true);
        const auto k = Builder::corners(c, size.x(), size.y(), y);
        const double z0 = size.z();
        const double z1 = std::max(ridge, z0 + 0.05);
        const Vector2d ridgeA = 0.5 * (k[0] + k[3]);
        const Vector2d ridgeB = 0.5 * (k[1] + k[2]);
        auto p3 = [](const Vector2d& p, double z) { return Vector3d(p.x(), p.y(), z); };
        const int roofMat = roof >= 0 ? roof : mat;
        // Roof slopes (CCW seen from outside/above).
        b.polygon3({p3(k[0], z0), p3(k[1], z0), p3(ridgeB, z1), p3(ridgeA, z1)}, roofMat);
        b.polygon3({p3(k[2], z0), p3(k[3], z0), p3(ridgeA, z1), p3(ridgeB, z1)}, roofMat);
        // Gable triangles at both ends.
        b.polygon3({p3(k[1], z0), p3(k[2], z0), p3(ridgeB, z1)}, sides[1]);
        b.polygon3({p3(k[3], z0), p3(k[0], z0), p3(ridgeA, z1)}, sides[3]);
    } else if (type == "dome") {
        // A geodesic-looking dome: `rows` rings of `sides` flat panels.
        const Vector2d c = centre();
        const double r = m.required("radius_m").asDouble(0.5, 200);
        int sides = 12;
        if (auto v = m.optional("sides")) {
            sides = static_cast<int>(v->asInt(6, 48));
        }
        int rings = 3;
        if (auto v = m.optional("rows")) {
            rings = static_cast<int>(v->asInt(1, 8));
        }
        const int mat = b.material(m.required("material"));
        const int top = optMaterial("top");
        const int door = optMaterial("door");
        m.finish();
        auto ringPoint = [&](int ring, int i) {
            const double el = 0.5 * std::numbers::pi * ring / (rings + 0.6);
            // Same azimuths on every ring keep each panel planar (a trapezoid).
            const double a = 2 * std::numbers::pi * i / sides;
            const double rr = r * std::cos(el);
            return Vector3d(c.x() + rr * std::cos(a), c.y() + rr * std::sin(a), r * std::sin(el));
        };
        for (int ring = 0; ring < rings; ++ring) {
            for (int i = 0; i < sides; ++i) {
                const Vector3d a0 = ringPoint(ring, i);
                const Vector3d a1 = ringPoint(ring, i + 1);
                const Vector3d b0 = ringPoint(ring + 1, i);
                const Vector3d b1 = ringPoint(ring + 1, i + 1);
                const int faceMat = (ring == 0 && i == 0 && door >= 0) ? door : mat;
                b.polygon3({a0, a1, b1, b0}, faceMat);
            }
        }
        std::vector<Vector3d> cap;
        for (int i = 0; i < sides; ++i) {
            cap.push_back(ringPoint(rings, i));
        }
        b.polygon3(cap, top >= 0 ? top : mat);
        b.scene.footprints.push_back({c, r, r, 0.0});
    } else if (type == "mast") {
        // A lattice antenna mast: a thin square tower with a crossbar near the top.
        const Vector2d c = centre();
        const double h = m.required("height_m").asDouble(0.5, 200);
        double w = 0.3;
        if (auto v = m.optional("width_m")) {
            w = v->asDouble(0.02, 5);
        }
        const int mat = b.material(m.required("material"));
        m.finish();
        b.box(c, w, w, h, 0.0, 0.0, {mat, mat, mat, mat}, -1, true);
        b.box(c, 2.0, 0.08, 0.08, 0.3, h - 0.5, {mat, mat, mat, mat}, -1, false);
    }
}

void buildGround(Scene& scene) {
    // Tileable sastrugi relief: integer wave numbers, mostly along the ripple
    // direction. Gradients are analytic; albedo varies a little with relief.
    const int n = 256;
    const double tile = scene.groundTileM;
    scene.groundGradient = cv::Mat(n, n, CV_32FC2, cv::Scalar::all(0));
    scene.groundAlbedo = cv::Mat(n, n, CV_32F, cv::Scalar(1.0));
    std::mt19937_64 rng(stableHash(scene.name + "/ground"));
    auto unit = [&rng] { return uniform01(rng); };
    const double dir = degToRad(scene.ground.rippleDirectionDeg);
    const double amp0 = scene.ground.rippleAmplitude;
    struct Wave {
        double kx, ky, phase, amp;
    };
    std::vector<Wave> waves;
    for (int i = 0; i < 24; ++i) {
        // Ripples run along `dir`: their wave vector is perpendicular to it.
        const double wl = scene.ground.rippleWavelengthM * (0.5 + 1.5 * unit());
        const double a = dir + std::numbers::pi / 2 + (unit() - 0.5) * 0.6;
        const double kx = std::round(tile / wl * std::cos(a));
        const double ky = std::round(tile / wl * std::sin(a));
        if (kx == 0 && ky == 0) {
            continue;
        }
        waves.push_back({kx, ky, 2 * std::numbers::pi * unit(),
                         amp0 * (0.4 + 0.6 * unit()) / std::sqrt(1.0 + i)});
    }
    // Relief height in metres per unit amplitude: ~3 cm ripples.
    const double hM = 0.03;
    for (int r = 0; r < n; ++r) {
        for (int col = 0; col < n; ++col) {
            // Texture column -> +x, row -> -y (see the ground homography).
            const double x = tile * col / n;
            const double y = -tile * r / n;
            double gx = 0, gy = 0, h = 0;
            for (const Wave& w : waves) {
                const double kx = 2 * std::numbers::pi * w.kx / tile;
                const double ky = 2 * std::numbers::pi * w.ky / tile;
                const double arg = kx * x + ky * y + w.phase;
                h += w.amp * std::sin(arg);
                gx += w.amp * kx * std::cos(arg);
                gy += w.amp * ky * std::cos(arg);
            }
            scene.groundGradient.at<cv::Vec2f>(r, col) =
                cv::Vec2f(static_cast<float>(hM * gx), static_cast<float>(hM * gy));
            scene.groundAlbedo.at<float>(r, col) = static_cast<float>(1.0 + 0.012 * h);
        }
    }
}

}  // namespace

Eigen::Vector3d Face::centroidM() const {
    Eigen::Vector2d s = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : polygonM) {
        s += p;
    }
    return pointM(s / static_cast<double>(polygonM.size()));
}

bool Footprint::contains(const Eigen::Vector2d& pM, double marginM) const {
    const Eigen::Vector2d d = pM - centreM;
    const double lx = d.x() * std::cos(yawRad) + d.y() * std::sin(yawRad);
    const double ly = -d.x() * std::sin(yawRad) + d.y() * std::cos(yawRad);
    return std::abs(lx) <= halfXM + marginM && std::abs(ly) <= halfYM + marginM;
}

bool polygonContains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
    bool inside = false;
    const std::size_t n = polygon.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const Eigen::Vector2d& a = polygon[i];
        const Eigen::Vector2d& b = polygon[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
            inside = !inside;
        }
    }
    return inside;
}

localize::SiteDescription Scene::siteDescription() const {
    std::vector<localize::Place> ps;
    for (const ScenePlace& p : places) {
        ps.push_back(p.place);
    }
    return localize::SiteDescription(name, origin, ps, edgesById);
}

int Scene::placeIdAt(const Eigen::Vector2d& pM) const {
    for (const ScenePlace& p : places) {
        if (!p.place.extentM.empty() && polygonContains(p.place.extentM, pM)) {
            return p.place.id;
        }
    }
    return -1;
}

const ScenePlace* Scene::placeByName(const std::string& placeName) const {
    for (const ScenePlace& p : places) {
        if (p.place.name == placeName) {
            return &p;
        }
    }
    return nullptr;
}

const ScenePlace* Scene::placeById(int id) const {
    for (const ScenePlace& p : places) {
        if (p.place.id == id) {
            return &p;
        }
    }
    return nullptr;
}

bool Scene::blocked(const Eigen::Vector2d& pM, double marginM) const {
    return std::any_of(footprints.begin(), footprints.end(),
                       [&](const Footprint& f) { return f.contains(pM, marginM); });
}

std::filesystem::path defaultPhotoDirectory() {
    if (const char* env = std::getenv("CAMPLOC_SIM_PHOTOS"); env != nullptr && *env != '\0') {
        return env;
    }
    return "/usr/share/doc/opencv-doc/examples/data";
}

static std::unique_ptr<Scene> parseSceneMap(YamlMap root, const std::filesystem::path& photoDir) {
    auto scene = std::make_unique<Scene>();
    {
        YamlMap site = root.required("site").asMap();
        scene->name = site.required("name").asNonEmptyString();
        YamlMap o = site.required("origin").asMap();
        scene->origin.latitudeDeg = o.required("latitude_deg").asDouble(-90, 90);
        scene->origin.longitudeDeg = o.required("longitude_deg").asDouble(-180, 180);
        scene->origin.heightM = o.required("height_m").asDouble(-1000, 10000);
        o.finish();
        if (auto v = site.optional("grid_angle_deg")) {
            scene->origin.gridAngleDeg = v->asDouble(-360, 360);
        }
        site.finish();
    }
    if (auto g = root.optional("ground")) {
        YamlMap gm = g->asMap();
        if (auto v = gm.optional("colour")) {
            scene->ground.colourBgr = readColour(*v);
        }
        if (auto v = gm.optional("ripple_amplitude")) {
            scene->ground.rippleAmplitude = v->asDouble(0, 5);
        }
        if (auto v = gm.optional("ripple_wavelength_m")) {
            scene->ground.rippleWavelengthM = v->asDouble(0.2, 20);
        }
        if (auto v = gm.optional("ripple_direction_deg")) {
            scene->ground.rippleDirectionDeg = v->asDouble(-360, 360);
        }
        gm.finish();
    }
    Builder b{*scene, {}};
    if (auto mats = root.optional("materials")) {
        YamlMap mm = mats->asMap();
        for (const std::string& key : mm.keys()) {
            const YamlValue v = mm.required(key);
            b.materialIndex[key] = static_cast<int>(scene->materials.size());
            scene->materials.push_back(loadMaterial(key, v, photoDir));
        }
        mm.finish();
    }
    if (auto structures = root.optional("structures")) {
        for (const YamlValue& s : structures->items()) {
            loadStructure(s, b);
        }
    }
    for (const YamlValue& pv : root.required("places").items()) {
        YamlMap pm = pv.asMap();
        ScenePlace sp;
        localize::Place& p = sp.place;
        p.id = static_cast<int>(pm.required("id").asInt(0, 250));
        p.name = pm.required("name").asNonEmptyString();
        if (auto v = pm.optional("tags")) {
            for (const YamlValue& t : v->items()) {
                p.tags.push_back(t.asNonEmptyString());
            }
        }
        if (auto v = pm.optional("rect_m")) {
            const std::vector<YamlValue> r = v->items();
            if (r.size() != 4) {
                v->fail("[x_min, y_min, x_max, y_max]");
            }
            const double x0 = r[0].asDouble(-kCoordLimitM, kCoordLimitM);
            const double y0 = r[1].asDouble(-kCoordLimitM, kCoordLimitM);
            const double x1 = r[2].asDouble(x0 + 0.1, kCoordLimitM);
            const double y1 = r[3].asDouble(y0 + 0.1, kCoordLimitM);
            p.extentM = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
        }
        if (auto v = pm.optional("extent_m")) {
            if (!p.extentM.empty()) {
                v->failMessage("give either rect_m or extent_m, not both");
            }
            for (const YamlValue& c : v->items()) {
                p.extentM.push_back(readVec2(c, -kCoordLimitM, kCoordLimitM));
            }
            if (p.extentM.size() < 3) {
                v->fail("a polygon of at least 3 corners");
            }
        }
        if (p.extentM.empty()) {
            pm.value().failMessage("a place needs rect_m or extent_m (its region)");
        }
        if (auto v = pm.optional("centroid_m")) {
            p.centroidM = readVec2(*v, -kCoordLimitM, kCoordLimitM);
        } else {
            Eigen::Vector2d s = Eigen::Vector2d::Zero();
            for (const Eigen::Vector2d& c : p.extentM) {
                s += c;
            }
            p.centroidM = s / static_cast<double>(p.extentM.size());
        }
        if (auto v = pm.optional("indoor")) {
            sp.indoor = v->asBool();
        }
        if (auto v = pm.optional("grids")) {
            for (const YamlValue& gv : v->items()) {
                YamlMap gm = gv.asMap();
                localize::SurveyGrid g;
                g.name = gm.required("name").asNonEmptyString();
                g.originM = readVec2(gm.required("origin_m"), -kCoordLimitM, kCoordLimitM);
                g.spacingM = gm.required("spacing_m").asDouble(0.01, 100);
                if (auto x = gm.optional("rows")) {
                    g.rows = static_cast<int>(x->asInt(1, 100));
                }
                if (auto x = gm.optional("cols")) {
                    g.cols = static_cast<int>(x->asInt(1, 100));
                }
                if (auto x = gm.optional("headings")) {
                    g.headings = static_cast<int>(x->asInt(1, 360));
                }
                gm.finish();
                for (int cell = 0; cell < g.cellCount(); ++cell) {
                    if (!polygonContains(p.extentM, g.cellCentreM(cell))) {
                        gv.failMessage(fmt::format("grid '{}' cell {} lies outside place '{}'",
                                                   g.name, cell, p.name));
                    }
                }
                p.grids.push_back(g);
            }
        }
        pm.finish();
        scene->places.push_back(sp);
    }
    if (auto edges = root.optional("edges")) {
        for (const YamlValue& e : edges->items()) {
            const std::vector<YamlValue> ab = e.items();
            if (ab.size() != 2) {
                e.fail("an edge [place_id, place_id]");
            }
            scene->edgesById.emplace_back(static_cast<int>(ab[0].asInt(0, 250)),
                                          static_cast<int>(ab[1].asInt(0, 250)));
        }
    }
    if (auto routes = root.optional("routes")) {
        // Named routes for the drive generator; every stop must be a place.
        YamlMap rm = routes->asMap();
        for (const std::string& key : rm.keys()) {
            for (const YamlValue& stop : rm.required(key).items()) {
                std::string placeName = stop.asNonEmptyString();
                scene->routes[key].push_back(placeName);
                if (placeName.front() == '*') {
                    placeName.erase(0, 1);
                }
                if (scene->placeByName(placeName) == nullptr) {
                    stop.failMessage(fmt::format("route '{}': unknown place '{}'", key, placeName));
                }
            }
        }
        rm.finish();
    }
    root.finish();
    try {
        (void)scene->siteDescription();
    } catch (const std::invalid_argument& e) {
        throw ConfigError(root.value().file() + ": " + e.what());
    }
    buildGround(*scene);
    return scene;
}

std::unique_ptr<Scene> loadScene(const std::filesystem::path& path,
                                 const std::filesystem::path& photoDir) {
    return parseSceneMap(loadYamlFile(path), photoDir);
}

std::unique_ptr<Scene> parseScene(const std::string& yamlText, const std::string& name,
                                  const std::filesystem::path& photoDir) {
    return parseSceneMap(loadYamlString(yamlText, name), photoDir);
}

}  // namespace camploc::sim
