// camploc map ...: building and inspecting map files.
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include <camploc/geometric/geo_map.h>
#include <camploc/localizer/site_map.h>
#include <camploc/mapping/geo_build.h>
#include <camploc/mapping/survey.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_map.h>

#include "commands.h"
#include "outputs.h"
#include "progress.h"

namespace camploc::tools {
namespace {

struct BuildArgs {
    std::string survey, site, out;
    std::vector<std::string> descriptors{"colour-hist-1x1"};
    std::vector<double> weights;
    int pca = -1;
    int lda = 0;
    int components = 3;
    bool bic = false;
    int maxComponents = 6;
    bool full = false;
    double floorFraction = 1e-3;
    int threads = 0;
    // Stage 2 (geometric) sections.
    bool geometric = false;
    std::string camera;  // default: camera.yaml next to the manifest
    int geoMaxFeatures = 300;
    int geoMaxViews = 12;
    int geoMaxKeypoints = 1800;
    double geoDownscale = 1.0;
    bool geoSelectionRule = false;
};

[[noreturn]] void failWith(const Error& e) {
    throw std::runtime_error(e.message);
}

}  // namespace

void registerEvalCommands(CLI::App& app);  // eval_commands.cpp

void registerTopoCommands(CLI::App& app) {
    registerEvalCommands(app);
    CLI::App* map = sharedSubcommand(app, "map", "map files");
    auto a = std::make_shared<BuildArgs>();
    CLI::App* build =
        map->add_subcommand("build", "build a map file (site + topological model) from a survey");
    build->add_option("--survey", a->survey, "survey manifest (CSV, docs/formats.md)")->required();
    build->add_option("--site", a->site, "site description (YAML)")->required();
    build
        ->add_option("--out", a->out,
                     "map file to write (replaced if it exists; never one of the inputs: the "
                     "manifest, the site, the camera file or a survey image)")
        ->required();
    build->add_option("--descriptor", a->descriptors,
                      "descriptor(s); several are fused (e.g. colour-hist-1x1 hu-rgb)");
    build->add_option("--weight", a->weights, "fusion weight per descriptor (default 1)");
    build->add_option("--pca", a->pca, "PCA components (-1 = descriptor default, 0 = none)");
    build
        ->add_option("--lda", a->lda,
                     "after the PCA, project onto this many linear discriminants of the places "
                     "(0 = off; at most places - 1)")
        ->check(CLI::Range(0, 100000));
    build->add_option("--components", a->components, "mixture components per place")
        ->check(CLI::Range(1, 64));
    build->add_flag("--bic", a->bic, "choose the component count by BIC (1..--max-components)");
    build->add_option("--max-components", a->maxComponents, "largest count tried with --bic")
        ->check(CLI::Range(1, 64));
    build->add_flag("--full-covariance", a->full, "full instead of diagonal covariances");
    build
        ->add_option("--variance-floor", a->floorFraction,
                     "variance floor as a fraction of the pooled variance")
        ->check(CLI::PositiveNumber);
    build->add_option("--threads", a->threads, "worker threads (0 = all cores)");
    build->add_flag("--geometric", a->geometric,
                    "also build the geometric stage: one geo.<place id> section per place with "
                    "posed survey images");
    build->add_option("--camera", a->camera,
                      "camera intrinsics of the survey images (YAML, docs/formats.md; default: "
                      "camera.yaml next to the manifest)");
    build->add_option("--geo-max-features", a->geoMaxFeatures, "SIFT keypoints per reference view")
        ->check(CLI::Range(10, 100000))
        ->capture_default_str();
    build
        ->add_option("--geo-max-views", a->geoMaxViews,
                     "reference views kept per place (farthest-point sampling; 0 = all)")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    build
        ->add_option("--geo-max-keypoints", a->geoMaxKeypoints,
                     "keypoints per place (shared among its views; 0 = no cap)")
        ->check(CLI::Range(0, 100000000))
        ->capture_default_str();
    build
        ->add_option("--geo-downscale", a->geoDownscale,
                     "detect SIFT on images resized by this factor (0, 1]")
        ->check(CLI::Range(0.01, 1.0))
        ->capture_default_str();
    build->add_flag("--geo-selection-rule", a->geoSelectionRule,
                    "apply the dissertation's keypoint selection rule (20% / 80%)");
    build->callback([a] {
        const localize::SiteDescription site = localize::loadSiteDescription(a->site);
        const localize::SurveyManifest survey = localize::loadSurveyManifest(a->survey);
        // Checked before the training, which can take minutes.
        std::vector<InputPath> inputs{{"--survey", a->survey}, {"--site", a->site}};
        if (a->geometric) {
            inputs.push_back({"--camera", a->camera.empty() ? survey.folder / "camera.yaml"
                                                            : std::filesystem::path(a->camera)});
        }
        for (const localize::SurveyImage& img : survey.images) {
            inputs.push_back({"survey image", survey.imagePath(img)});
        }
        refuseOutputThatIsAnInput("--out", a->out, inputs);
        localize::TopoTrainOptions o;
        o.descriptors = a->descriptors;
        o.weights = a->weights;
        o.pcaComponents = a->pca;
        o.discriminantComponents = a->lda;
        o.gmm.components = a->components;
        o.gmm.chooseByBic = a->bic;
        o.gmm.maxComponents = a->maxComponents;
        o.gmm.covariance =
            a->full ? localize::CovarianceType::kFull : localize::CovarianceType::kDiagonal;
        o.gmm.floorFraction = a->floorFraction;
        o.threads = a->threads > 0
                        ? a->threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        fmt::print(stderr, "map build: {} images of {} places, descriptors {}, {} threads\n",
                   survey.images.size(), site.placeCount(), fmt::join(o.descriptors, "+"),
                   o.threads);
        ProgressBar bar;
        Result<localize::TopoModel> model = localize::buildTopoModel(
            survey, site, o,
            [&](std::string_view s, std::size_t d, std::size_t t) { bar(s, d, t); });
        bar.finish();
        if (!model) {
            failWith(model.error());
        }
        localize::MapFileWriter writer;
        if (Status s = localize::addTopoSections(writer, site, *model); !s) {
            failWith(s.error());
        }
        std::string geoSummary;
        if (a->geometric) {
            const std::filesystem::path cameraPath = a->camera.empty()
                                                         ? survey.folder / "camera.yaml"
                                                         : std::filesystem::path(a->camera);
            const localize::SurveyCamera camera = localize::loadSurveyCamera(cameraPath);
            localize::FeatureOptions fo;
            fo.maxFeatures = a->geoMaxFeatures;
            fo.downscale = a->geoDownscale;
            localize::ModelOptions mo;
            mo.selectionRule = a->geoSelectionRule;
            mo.maxViewsPerPlace = a->geoMaxViews;
            mo.maxKeypointsPerPlace = a->geoMaxKeypoints;
            fmt::print(stderr,
                       "map build: geometric stage, camera {} (fx {:.1f} px), at most {} views "
                       "and {} keypoints per place\n",
                       cameraPath.string(), camera.intrinsics.fxPx, a->geoMaxViews,
                       a->geoMaxKeypoints);
            Result<std::vector<std::unique_ptr<localize::GeometricModel>>> geo =
                localize::buildGeometricModels(
                    survey, site, camera.intrinsics, fo, mo,
                    [&](std::string_view s, std::size_t d, std::size_t t) { bar(s, d, t); });
            bar.finish();
            if (!geo) {
                failWith(geo.error());
            }
            std::vector<const localize::GeometricModel*> byPlace;
            int places = 0;
            std::size_t views = 0, keypoints = 0;
            for (const auto& m : *geo) {
                byPlace.push_back(m.get());
                if (m) {
                    ++places;
                    views += m->views().size();
                    keypoints += m->locationDbKeypoints();
                }
            }
            if (Status s = localize::addGeometricSections(writer, site, byPlace); !s) {
                failWith(s.error());
            }
            geoSummary = fmt::format("; geometric: {} places, {} views, {} keypoints", places,
                                     views, keypoints);
        }
        if (Status s = writer.write(a->out); !s) {
            failWith(s.error());
        }
        fmt::print("{}: {} places, {} channel(s)", a->out, model->placeCount(),
                   model->channels().size());
        for (const localize::TopoChannel& c : model->channels()) {
            fmt::print(", {} {} -> {}", c.descriptor.name(), c.descriptor.size(),
                       c.pca ? c.pca->outputSize() : c.descriptor.size());
        }
        fmt::print("{}\n", geoSummary);
    });

    auto infoPath = std::make_shared<std::string>();
    CLI::App* info = map->add_subcommand("info", "validate a map file and list its sections");
    info->add_option("file", *infoPath, "map file")->required();
    info->callback([infoPath] {
        Result<localize::MapFileReader> reader = localize::MapFileReader::open(*infoPath);
        if (!reader) {
            failWith(reader.error());
        }
        fmt::print("{}: map file version {}\n", *infoPath, localize::kMapFileVersion);
        for (const std::string& n : reader->sectionNames()) {
            fmt::print("  section {:<20} {} bytes\n", n, reader->section(n)->size());
        }
        Result<std::shared_ptr<const localize::SiteMap>> siteMap = localize::readSiteMap(*reader);
        if (!siteMap) {
            failWith(siteMap.error());
        }
        const localize::SiteMap& m = **siteMap;
        fmt::print("site {}: {} places; topological model:", m.site->name(), m.site->placeCount());
        for (const localize::TopoChannel& c : m.topo->channels()) {
            int comps = 0;
            for (const localize::GaussianMixture& g : c.mixtures) {
                comps += g.componentCount();
            }
            fmt::print(" {} (weight {}, {} -> {} values, {} mixture components)",
                       c.descriptor.name(), c.weight, c.descriptor.size(),
                       c.pca ? c.pca->outputSize() : c.descriptor.size(), comps);
        }
        fmt::print("\n");
        const std::vector<std::unique_ptr<localize::GeometricModel>>* geo = &m.geometric;
        int places = 0;
        for (std::size_t p = 0; p < geo->size(); ++p) {
            const localize::GeometricModel* g = (*geo)[p].get();
            if (g == nullptr) {
                continue;
            }
            ++places;
            const localize::Place& place = m.site->places()[p];
            std::size_t keypoints = 0;
            for (const localize::ReferenceView& v : g->views()) {
                keypoints += v.features.keypoints.size();
            }
            const std::string section = localize::geometricSectionName(place.id);
            fmt::print(
                "  geometric place {:>3} {:<20} {:>4} views {:>4} cells {:>7} keypoints "
                "{:>9} bytes\n",
                place.id, place.name, g->views().size(), g->cells().size(), keypoints,
                reader->section(section)->size());
        }
        fmt::print("geometric stage: {}\n",
                   places == 0 ? std::string("none (no geo.* sections)")
                               : fmt::format("{} of {} places", places, geo->size()));
    });
}

}  // namespace camploc::tools
