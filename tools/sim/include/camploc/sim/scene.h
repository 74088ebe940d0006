// The camp simulator's scene: a polar camp in the site frame (x east, y north,
// z up, metres) made of textured planar faces, plus the places (topological
// nodes) and their adjacency. Loaded from a scene file (YAML, see
// docs/simulator.md); the scene also yields the site description the map
// builder reads.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <camploc/site/site.h>

namespace camploc::sim {

/// A texture with its mip levels (level 0 is full resolution) and how it is
/// laid on a face.
struct Material {
    std::string name;
    std::vector<cv::Mat> levels;  ///< CV_8UC3 BGR, each half the size of the one before
    /// Metres covered by one texture repetition along the face's u and v
    /// axes; when `stretch` is set the texture covers the face exactly once.
    double repeatUM = 1.0;
    double repeatVM = 1.0;
    bool stretch = false;
    /// Lit by the sun (outdoor surfaces) or by constant interior light.
    bool interior = false;
    /// Fraction of the light a surface reflects beyond its texture colour
    /// (1 = as textured); lets snow-covered tops stay bright.
    double albedo = 1.0;
};

/// A planar convex polygon with a texture. Points are origin + a*uAxis + b*vAxis
/// for (a, b) in metres in `polygonM`; the texture's column grows along u and
/// its row along v. The face is seen from the side its normal v x u points
/// to; from there u runs to the right and v down, so the texture is not mirrored.
struct Face {
    Eigen::Vector3d originM = Eigen::Vector3d::Zero();
    Eigen::Vector3d uAxis = Eigen::Vector3d::UnitX();
    Eigen::Vector3d vAxis = -Eigen::Vector3d::UnitZ();
    std::vector<Eigen::Vector2d> polygonM;  ///< convex, >= 3 corners
    double widthM = 1.0;                    ///< u extent the texture stretches over
    double heightM = 1.0;                   ///< v extent the texture stretches over
    int material = 0;                       ///< index into Scene::materials
    bool twoSided = false;
    /// Faces on the ground (pads, floors, tracks) are drawn before everything
    /// standing on them.
    bool onGround = false;

    Eigen::Vector3d normal() const { return vAxis.cross(uAxis).normalized(); }
    Eigen::Vector3d pointM(const Eigen::Vector2d& ab) const {
        return originM + ab.x() * uAxis + ab.y() * vAxis;
    }
    Eigen::Vector3d centroidM() const;
};

/// An area the camera must not be placed in when sampling survey poses
/// (the footprint of a solid structure), axis-aligned after rotation by yaw.
struct Footprint {
    Eigen::Vector2d centreM = Eigen::Vector2d::Zero();
    double halfXM = 0.0;
    double halfYM = 0.0;
    double yawRad = 0.0;
    bool contains(const Eigen::Vector2d& pM, double marginM) const;
};

/// A place of the scene: the site description's place plus simulator hints.
struct ScenePlace {
    localize::Place place;
    /// Indoor places get no sun, fog or blowing snow in their survey conditions.
    bool indoor = false;
};

struct SnowGround {
    cv::Scalar colourBgr{246, 244, 240};
    double rippleAmplitude = 1.0;  ///< sastrugi relief, 0 = flat
    double rippleWavelengthM = 1.6;
    double rippleDirectionDeg = 30.0;  ///< direction the ripples run along
};

class Scene {
public:
    std::string name;
    localize::GeodeticOrigin origin;
    SnowGround ground;
    std::vector<Material> materials;
    std::vector<Face> faces;
    std::vector<Footprint> footprints;
    std::vector<ScenePlace> places;
    std::vector<std::pair<int, int>> edgesById;
    /// Named drives: place names in visiting order, '*' before a name marks a
    /// kidnapping (a teleport there), as in Table 4.4 of the dissertation.
    std::map<std::string, std::vector<std::string>> routes;
    /// The ground's snow texture: tileable relief gradients (CV_32FC2,
    /// d height / dx, d height / dy) and albedo variation (CV_32FC1), one
    /// tile covering groundTileM metres.
    cv::Mat groundGradient;
    cv::Mat groundAlbedo;
    double groundTileM = 12.8;

    /// The site description (places, tags, edges, origin, grids) in the
    /// foundation's format. Throws std::invalid_argument when invalid.
    localize::SiteDescription siteDescription() const;
    /// Id of the first place whose extent contains the point, or -1.
    int placeIdAt(const Eigen::Vector2d& pM) const;
    const ScenePlace* placeByName(const std::string& placeName) const;
    const ScenePlace* placeById(int id) const;
    /// True when a camera at pM would stand inside a solid structure.
    bool blocked(const Eigen::Vector2d& pM, double marginM) const;
};

/// Where the photographs used as textures come from: $CAMPLOC_SIM_PHOTOS, or
/// Debian's opencv-doc examples folder.
std::filesystem::path defaultPhotoDirectory();

/// Loads a scene file. Errors are ConfigError naming file:line:col and key;
/// unknown keys are errors. `photoDir` is where `photo:` textures are looked up.
std::unique_ptr<Scene> loadScene(const std::filesystem::path& path,
                                 const std::filesystem::path& photoDir = defaultPhotoDirectory());
std::unique_ptr<Scene> parseScene(const std::string& yamlText, const std::string& name,
                                  const std::filesystem::path& photoDir = defaultPhotoDirectory());

/// Point-in-polygon (even-odd rule).
bool polygonContains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace camploc::sim
