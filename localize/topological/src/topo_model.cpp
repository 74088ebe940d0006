#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include <camploc/topological/topo_model.h>

namespace camploc::localize {
namespace {

// Version 2 added the descriptors' exposure-normalisation flag; version 3 the
// HOG descriptor kind; version 4 the histograms' -soft flag as bit 1 of the
// normalise byte (bit 0: -norm). Versions 1 to 3 are still read.
constexpr std::uint32_t kTopoSectionVersion = 4;
constexpr std::uint32_t kOldestTopoSectionVersion = 1;

void writeDescriptor(ByteWriter& w, const DescriptorConfig& c) {
    w.str(c.name());
    w.u8(static_cast<std::uint8_t>(c.kind));
    w.u8(c.colour ? 1 : 0);
    w.u8(c.hsv ? 1 : 0);
    w.u8(static_cast<std::uint8_t>((c.normalise ? 1 : 0) | (c.soft ? 2 : 0)));
    w.i32(c.gridRows);
    w.i32(c.gridCols);
    w.i32(c.bins);
    w.i32(c.widthPx);
    w.i32(c.heightPx);
    w.i32(c.patchPx);
}

DescriptorConfig readDescriptor(ByteReader& r, std::uint32_t version) {
    DescriptorConfig c;
    const std::string name = r.str();
    const std::uint8_t kind = r.u8();
    c.colour = r.u8() != 0;
    c.hsv = r.u8() != 0;
    const std::uint8_t flags = version >= 2 ? r.u8() : 0;
    c.normalise = (flags & 1) != 0;
    c.soft = version >= 4 && (flags & 2) != 0;
    c.gridRows = r.i32();
    c.gridCols = r.i32();
    c.bins = r.i32();
    c.widthPx = r.i32();
    c.heightPx = r.i32();
    c.patchPx = r.i32();
    // On an error the caller still asks the result for its size(): return the
    // defaults, never the out-of-range values just read (their product can
    // overflow).
    if (!r.ok()) {
        return DescriptorConfig{};
    }
    const std::uint8_t lastKind = version >= 3
                                      ? static_cast<std::uint8_t>(DescriptorKind::kHog)
                                      : static_cast<std::uint8_t>(DescriptorKind::kThumbnail);
    if (kind > lastKind || c.gridRows < 1 || c.gridCols < 1 || c.gridRows > 16 || c.gridCols > 16 ||
        c.bins < 2 || c.bins > 256 || c.widthPx < 1 || c.heightPx < 1 || c.widthPx > 4096 ||
        c.heightPx > 4096 || c.patchPx < 1) {
        r.setError(fmt::format("descriptor '{}': parameters out of range", name));
        return DescriptorConfig{};
    }
    c.kind = static_cast<DescriptorKind>(kind);
    if (c.kind == DescriptorKind::kHog &&
        (c.widthPx % c.patchPx != 0 || c.heightPx % c.patchPx != 0 || c.widthPx < 2 * c.patchPx ||
         c.heightPx < 2 * c.patchPx)) {
        r.setError(fmt::format("descriptor '{}': HOG image not a whole number of cells", name));
        return DescriptorConfig{};
    }
    if (c.name() != name) {
        r.setError(fmt::format("descriptor '{}': parameters describe '{}'", name, c.name()));
    }
    return c;
}

}  // namespace

Eigen::VectorXd TopoChannel::reduce(const std::vector<double>& raw) const {
    const Eigen::Map<const Eigen::VectorXd> x(raw.data(), static_cast<Eigen::Index>(raw.size()));
    if (pca) {
        return pca->project(x);
    }
    return x;
}

TopoModel::TopoModel(std::size_t placeCount, std::vector<TopoChannel> channels,
                     std::vector<double> lostThresholds)
    : placeCount_(placeCount),
      channels_(std::move(channels)),
      lostThresholds_(std::move(lostThresholds)) {}

Result<std::vector<double>> TopoModel::logLikelihoods(const cv::Mat& image) const {
    std::vector<std::vector<double>> raw;
    raw.reserve(channels_.size());
    for (const TopoChannel& c : channels_) {
        Result<std::vector<double>> d = computeDescriptor(c.descriptor, image);
        if (!d) {
            return d.error();
        }
        raw.push_back(std::move(d).value());
    }
    return logLikelihoodsFromRaw(raw);
}

std::vector<double> TopoModel::logLikelihoodsFromRaw(
    const std::vector<std::vector<double>>& raw) const {
    std::vector<double> ll(placeCount_, 0.0);
    for (std::size_t c = 0; c < channels_.size(); ++c) {
        const TopoChannel& ch = channels_[c];
        const Eigen::VectorXd x = ch.reduce(raw[c]);
        for (std::size_t p = 0; p < placeCount_; ++p) {
            ll[p] += ch.weight * ch.mixtures[p].logLikelihood(x);
        }
    }
    return ll;
}

bool TopoModel::isOutlier(const std::vector<double>& ll) const {
    if (lostThresholds_.size() != ll.size()) {
        return false;
    }
    for (std::size_t p = 0; p < ll.size(); ++p) {
        if (ll[p] >= lostThresholds_[p]) {
            return false;
        }
    }
    return true;
}

Status TopoModel::writeSections(MapFileWriter& writer) const {
    ByteWriter desc, pca, mix, lost;
    desc.u32(kTopoSectionVersion);
    desc.u64(placeCount_);
    desc.u64(channels_.size());
    pca.u32(kTopoSectionVersion);
    mix.u32(kTopoSectionVersion);
    for (const TopoChannel& c : channels_) {
        writeDescriptor(desc, c.descriptor);
        desc.f64(c.weight);
        pca.u8(c.pca ? 1 : 0);
        if (c.pca) {
            c.pca->write(pca);
        }
        mix.u64(c.mixtures.size());
        for (const GaussianMixture& g : c.mixtures) {
            g.write(mix);
        }
    }
    lost.u32(kTopoSectionVersion);
    lost.u64(lostThresholds_.size());
    lost.f64s(lostThresholds_.data(), lostThresholds_.size());
    for (auto [name, w] : {std::pair{"topo.descriptors", &desc}, std::pair{"topo.pca", &pca},
                           std::pair{"topo.mixtures", &mix}, std::pair{"topo.lost", &lost}}) {
        if (Status s = writer.addSection(name, w->take()); !s) {
            return s;
        }
    }
    return {};
}

Result<TopoModel> TopoModel::readSections(const MapFileReader& reader,
                                          std::optional<std::size_t> expectedPlaces) {
    std::string_view bytes[4];
    const char* names[4] = {"topo.descriptors", "topo.pca", "topo.mixtures", "topo.lost"};
    for (int i = 0; i < 4; ++i) {
        Result<std::string_view> s = reader.section(names[i]);
        if (!s) {
            return s.error();
        }
        bytes[i] = *s;
    }
    const auto ctx = [&](int i) {
        return fmt::format("{}: section '{}'", reader.name(), names[i]);
    };
    ByteReader desc(bytes[0], ctx(0)), pca(bytes[1], ctx(1)), mix(bytes[2], ctx(2)),
        lost(bytes[3], ctx(3));
    ByteReader* all[4] = {&desc, &pca, &mix, &lost};
    std::uint32_t descVersion = 0;
    for (ByteReader* r : all) {
        const std::uint32_t v = r->u32();
        if (r->ok() && v > kTopoSectionVersion) {
            r->setError(
                fmt::format("version {} is newer than this build reads ({} to {}); "
                            "update camploc to a release that reads it",
                            v, kOldestTopoSectionVersion, kTopoSectionVersion));
        } else if (r->ok() && v < kOldestTopoSectionVersion) {
            r->setError(
                fmt::format("version {}, expected {} to {}; rebuild the map with "
                            "'camploc map build'",
                            v, kOldestTopoSectionVersion, kTopoSectionVersion));
        }
        if (r == &desc) {
            descVersion = v;
        }
    }
    const std::size_t places = desc.count(100000, "place count");
    const std::size_t channelCount = desc.count(64, "channel count");
    if (desc.ok() && (places == 0 || channelCount == 0)) {
        desc.setError("no places or no channels");
    }
    if (desc.ok() && expectedPlaces && places != *expectedPlaces) {
        desc.setError(
            fmt::format("{} places, but the site description has {}", places, *expectedPlaces));
    }
    std::vector<TopoChannel> channels;
    for (std::size_t c = 0; c < channelCount && desc.ok() && pca.ok() && mix.ok(); ++c) {
        TopoChannel ch;
        ch.descriptor = readDescriptor(desc, descVersion);
        ch.weight = desc.f64();
        if (desc.ok() && !(std::isfinite(ch.weight) && ch.weight > 0)) {
            desc.setError(fmt::format("channel {}: weight must be > 0", c + 1));
        }
        if (pca.u8() != 0) {
            ch.pca = PcaBasis::read(pca);
            if (pca.ok() && ch.pca->inputSize() != ch.descriptor.size()) {
                pca.setError(fmt::format("channel {}: PCA input size {} != descriptor size {}",
                                         c + 1, ch.pca->inputSize(), ch.descriptor.size()));
            }
        }
        const int modelled = ch.pca ? ch.pca->outputSize() : ch.descriptor.size();
        const std::size_t mixtures = mix.count(100000, "mixture count");
        if (mix.ok() && mixtures != places) {
            mix.setError(
                fmt::format("channel {}: {} mixtures for {} places", c + 1, mixtures, places));
        }
        for (std::size_t p = 0; p < mixtures && mix.ok(); ++p) {
            ch.mixtures.push_back(GaussianMixture::read(mix));
            if (mix.ok() && ch.mixtures.back().dimension() != modelled) {
                mix.setError(fmt::format("channel {} place {}: mixture dimension {} != {}", c + 1,
                                         p, ch.mixtures.back().dimension(), modelled));
            }
        }
        channels.push_back(std::move(ch));
    }
    const std::size_t thresholds = lost.count(100000, "threshold count");
    std::vector<double> thr(thresholds);
    if (lost.ok() && thresholds != places) {
        lost.setError(fmt::format("{} thresholds for {} places", thresholds, places));
    }
    if (lost.ok()) {
        lost.f64s(thr.data(), thr.size());
    }
    // The section that failed first is the bad one; only then the trailing
    // bytes, which a section stopped early by another's error always has.
    for (ByteReader* r : all) {
        if (Status s = r->status(); !s) {
            return s.error();
        }
    }
    for (ByteReader* r : all) {
        if (!r->atEnd()) {
            r->setError(fmt::format("{} unexpected trailing bytes", r->remaining()));
            return r->status().error();
        }
    }
    return TopoModel(places, std::move(channels), std::move(thr));
}

Result<std::vector<FusionPart>> parseFusion(const std::string& spec) {
    std::vector<FusionPart> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t plus = spec.find('+', start);
        const std::string item = spec.substr(start, plus - start);
        FusionPart part;
        const std::size_t colon = item.find(':');
        part.descriptor = item.substr(0, colon);
        if (colon != std::string::npos) {
            const std::string w = item.substr(colon + 1);
            const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), part.weight);
            if (ec != std::errc() || ptr != w.data() + w.size() || !std::isfinite(part.weight) ||
                part.weight <= 0) {
                return fail(
                    ErrorCode::kInvalidArgument,
                    fmt::format("descriptor set '{}': weight '{}' is not a number > 0", spec, w));
            }
        }
        Result<DescriptorConfig> c = parseDescriptorName(part.descriptor);
        if (!c) {
            return fail(c.error().code,
                        fmt::format("descriptor set '{}': {}", spec, c.error().message));
        }
        part.descriptor = c->name();
        parts.push_back(std::move(part));
        if (plus == std::string::npos) {
            break;
        }
        start = plus + 1;
    }
    return parts;
}

std::string fusionName(const std::vector<FusionPart>& parts) {
    std::string out;
    for (const FusionPart& p : parts) {
        if (!out.empty()) {
            out += '+';
        }
        out += p.descriptor;
        if (p.weight != 1.0) {
            out += fmt::format(":{:g}", p.weight);
        }
    }
    return out;
}

std::string_view toString(ClassifierKind kind) {
    switch (kind) {
        case ClassifierKind::kHmm:
            return "hmm";
        case ClassifierKind::kMaximumLikelihood:
            return "ml";
        case ClassifierKind::kNaiveBayes:
            return "bayes";
    }
    return "?";
}

Result<ClassifierKind> parseClassifier(std::string_view name) {
    if (name == "hmm") {
        return ClassifierKind::kHmm;
    }
    if (name == "ml") {
        return ClassifierKind::kMaximumLikelihood;
    }
    if (name == "bayes") {
        return ClassifierKind::kNaiveBayes;
    }
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("classifier '{}': expected hmm, ml or bayes", name));
}

TopoLocalizer::TopoLocalizer(const TopoModel& model,
                             const std::vector<std::vector<std::size_t>>& neighbours,
                             const LocalizerOptions& options)
    : model_(&model),
      options_(options),
      transitions_(neighbours, options.transitions),
      forward_(transitions_, options.filter),
      bayes_(model.placeCount()) {
    if (neighbours.size() != model.placeCount()) {
        throw std::invalid_argument(fmt::format("localizer: graph has {} places, model {}",
                                                neighbours.size(), model.placeCount()));
    }
}

void TopoLocalizer::reset() {
    forward_.reset();
    bayes_.reset();
}

TopoLocalizer::TopoLocalizer(const TopoLocalizer& other)
    : model_(other.model_),
      options_(other.options_),
      transitions_(other.transitions_),
      forward_(other.forward_, transitions_),  // the copy's own transitions
      bayes_(other.bayes_) {}

Result<PlaceBelief> TopoLocalizer::localize(const cv::Mat& image) {
    Result<std::vector<double>> ll = model_->logLikelihoods(image);
    if (!ll) {
        return ll.error();
    }
    return update(*ll);
}

Result<PlaceBelief> TopoLocalizer::update(const std::vector<double>& ll) {
    const bool outlier = options_.detectOutliers && model_->isOutlier(ll);
    switch (options_.classifier) {
        case ClassifierKind::kHmm:
            return forward_.update(Observation{&ll, outlier});
        case ClassifierKind::kMaximumLikelihood: {
            if (ll.size() != model_->placeCount()) {
                return fail(ErrorCode::kInvalidArgument, "localizer: wrong log-likelihood count");
            }
            PlaceBelief b = classifyMaximumLikelihood(ll);
            b.lost = outlier || b.confidence < options_.filter.minConfidence;
            return b;
        }
        case ClassifierKind::kNaiveBayes: {
            Result<PlaceBelief> b = bayes_.update(ll);
            if (b) {
                b->lost = outlier || b->confidence < options_.filter.minConfidence;
            }
            return b;
        }
    }
    return fail(ErrorCode::kInternal, "localizer: unknown classifier");
}

}  // namespace camploc::localize
