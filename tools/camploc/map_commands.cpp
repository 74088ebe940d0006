// camploc map ...: building and inspecting map files.
#include <memory>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include <camploc/localize/map_file.h>
#include <camploc/localize/site.h>
#include <camploc/localize/survey.h>
#include <camploc/localize/topo_map.h>

#include "commands.h"
#include "progress.h"

namespace camploc::tools {
namespace {

struct BuildArgs {
    std::string survey, site, out;
    std::vector<std::string> descriptors{"colour-hist-1x1"};
    std::vector<double> weights;
    int pca = -1;
    int components = 3;
    bool bic = false;
    int maxComponents = 6;
    bool full = false;
    double floorFraction = 1e-3;
    int threads = 0;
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
    build->add_option("--out", a->out, "map file to write")->required();
    build->add_option("--descriptor", a->descriptors,
                      "descriptor(s); several are fused (e.g. colour-hist-1x1 hu-rgb)");
    build->add_option("--weight", a->weights, "fusion weight per descriptor (default 1)");
    build->add_option("--pca", a->pca, "PCA components (-1 = descriptor default, 0 = none)");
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
    build->callback([a] {
        const localize::SiteDescription site = localize::loadSiteDescription(a->site);
        const localize::SurveyManifest survey = localize::loadSurveyManifest(a->survey);
        localize::TopoTrainOptions o;
        o.descriptors = a->descriptors;
        o.weights = a->weights;
        o.pcaComponents = a->pca;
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
        if (Status s = writer.write(a->out); !s) {
            failWith(s.error());
        }
        fmt::print("{}: {} places, {} channel(s)", a->out, model->placeCount(),
                   model->channels().size());
        for (const localize::TopoChannel& c : model->channels()) {
            fmt::print(", {} {} -> {}", c.descriptor.name(), c.descriptor.size(),
                       c.pca ? c.pca->outputSize() : c.descriptor.size());
        }
        fmt::print("\n");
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
        Result<localize::TopoMap> topo = localize::readTopoMap(*reader);
        if (!topo) {
            failWith(topo.error());
        }
        fmt::print("site {}: {} places; topological model:", topo->site->name(),
                   topo->site->placeCount());
        for (const localize::TopoChannel& c : topo->model->channels()) {
            int comps = 0;
            for (const localize::GaussianMixture& g : c.mixtures) {
                comps += g.componentCount();
            }
            fmt::print(" {} (weight {}, {} -> {} values, {} mixture components)",
                       c.descriptor.name(), c.weight, c.descriptor.size(),
                       c.pca ? c.pca->outputSize() : c.descriptor.size(), comps);
        }
        fmt::print("\n");
    });
}

}  // namespace camploc::tools
