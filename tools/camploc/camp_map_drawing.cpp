#include "camp_map_drawing.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <camploc/site/route.h>

namespace camploc::tools {

namespace {

bool isRestricted(const localize::Place& p) {
    return p.hasTag(localize::kRestrictedTag);
}

std::vector<cv::Point> polygon(const localize::Place& p, const CampProjection& px) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& c : p.extentM) {
        poly.push_back(px(c.x(), c.y()));
    }
    return poly;
}

}  // namespace

std::optional<Eigen::Vector2d> placeCentre(const localize::Place& p) {
    if (p.centroidM) {
        return *p.centroidM;
    }
    if (p.extentM.empty()) {
        return std::nullopt;
    }
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& v : p.extentM) {
        c += v;
    }
    return c / static_cast<double>(p.extentM.size());
}

void SiteBounds::grow(double x, double y) {
    minX = std::min(minX, x);
    maxX = std::max(maxX, x);
    minY = std::min(minY, y);
    maxY = std::max(maxY, y);
}

CampCanvas fittedCanvas(const SiteBounds& b, int sizePx, int marginPx, int headerPx) {
    const double span = std::max({b.maxX - b.minX, b.maxY - b.minY, 1.0});
    const double scale = (sizePx - 2 * marginPx) / span;
    const double minX = b.minX, minY = b.minY;
    CampCanvas c;
    c.size = cv::Size(sizePx, sizePx + headerPx);
    c.pxPerM = scale;
    c.px = [=](double x, double y) {
        return cv::Point(
            static_cast<int>(std::lround(marginPx + (x - minX) * scale)),
            static_cast<int>(std::lround(headerPx + sizePx - marginPx - (y - minY) * scale)));
    };
    return c;
}

CampCanvas scaledCanvas(const SiteBounds& b, double pxPerM, double marginM, int headerPx,
                        int footerPx) {
    const double minX = b.minX, maxY = b.maxY;
    CampCanvas c;
    c.size =
        cv::Size(static_cast<int>((b.maxX - b.minX + 2 * marginM) * pxPerM),
                 static_cast<int>((b.maxY - b.minY + 2 * marginM) * pxPerM) + headerPx + footerPx);
    c.pxPerM = pxPerM;
    c.px = [=](double x, double y) {
        return cv::Point(static_cast<int>(std::lround((x - minX + marginM) * pxPerM)),
                         headerPx + static_cast<int>(std::lround((maxY + marginM - y) * pxPerM)));
    };
    return c;
}

bool SiteBounds::empty() const {
    return !std::isfinite(minX);
}

SiteBounds siteBounds(const localize::SiteDescription& site) {
    const double inf = std::numeric_limits<double>::infinity();
    SiteBounds b{inf, inf, -inf, -inf};
    for (const localize::Place& p : site.places()) {
        for (const Eigen::Vector2d& v : p.extentM) {
            b.grow(v.x(), v.y());
        }
        if (const auto c = placeCentre(p)) {
            b.grow(c->x(), c->y());
        }
    }
    return b;
}

void drawPlaces(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
                const PlaceStyle& style) {
    for (const localize::Place& p : site.places()) {
        if (p.extentM.size() < 3) {
            continue;
        }
        const std::vector<std::vector<cv::Point>> poly{polygon(p, px)};
        const bool restricted = isRestricted(p);
        if (restricted || style.fill) {
            cv::fillPoly(img, poly, restricted ? style.restrictedFill : *style.fill, cv::LINE_AA);
        }
        if (restricted && style.hatch) {
            // Diagonal lines through the whole image, kept inside the extent.
            cv::Mat mask = cv::Mat::zeros(img.size(), CV_8UC1);
            cv::fillPoly(mask, poly, cv::Scalar(255));
            cv::Mat hatch = img.clone();
            for (int k = -img.rows; k < img.cols; k += 10) {
                cv::line(hatch, cv::Point(k, img.rows), cv::Point(k + img.rows, 0), *style.hatch, 1,
                         cv::LINE_AA);
            }
            hatch.copyTo(img, mask);
        }
        cv::polylines(img, poly, true, restricted ? style.restrictedOutline : style.outline,
                      restricted ? style.restrictedOutlineWidth : style.outlineWidth, cv::LINE_AA);
    }
}

void drawEdges(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
               const EdgeStyle& style) {
    for (std::size_t e = 0; e < site.edges().size(); ++e) {
        const localize::Place& a = site.places()[*site.indexOfId(site.edges()[e].first)];
        const localize::Place& b = site.places()[*site.indexOfId(site.edges()[e].second)];
        const auto ca = placeCentre(a);
        const auto cb = placeCentre(b);
        if (!ca || !cb) {
            continue;
        }
        const cv::Scalar colour = style.restrictedColour && (isRestricted(a) || isRestricted(b))
                                      ? *style.restrictedColour
                                      : style.colour;
        if (!style.viaWaypoints) {
            cv::line(img, px(ca->x(), ca->y()), px(cb->x(), cb->y()), colour, 1, cv::LINE_AA);
            continue;
        }
        std::vector<cv::Point> line{px(ca->x(), ca->y())};
        for (const Eigen::Vector2d& w : site.edgeDetails()[e].waypointsM) {
            line.push_back(px(w.x(), w.y()));
        }
        line.push_back(px(cb->x(), cb->y()));
        cv::polylines(img, std::vector<std::vector<cv::Point>>{line}, false, colour, 1,
                      cv::LINE_AA);
    }
}

namespace {

// The style's usual label of a place whose centre is at c.
std::vector<LabelText> usualLabel(const localize::Place& p, cv::Point c, const LabelStyle& style) {
    if (style.oneLine) {
        return {{fmt::format("{} {}", p.id, p.name), c + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX,
                 0.33}};
    }
    return {{std::to_string(p.id), c + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.45},
            {p.name, c + cv::Point(-static_cast<int>(p.name.size()) * 3, 14),
             cv::FONT_HERSHEY_PLAIN, 0.8}};
}

cv::Rect labelBox(const std::vector<LabelText>& texts) {
    cv::Rect box;
    for (const LabelText& t : texts) {
        int baseline = 0;
        const cv::Size size = cv::getTextSize(t.text, t.font, t.scale, 1, &baseline);
        const cv::Rect r(t.origin.x - 1, t.origin.y - size.height - 1, size.width + 2,
                         size.height + baseline + 2);
        box = box.area() == 0 ? r : (box | r);
    }
    return box;
}

}  // namespace

cv::Rect centreDot(cv::Point anchor, const LabelStyle& style) {
    const int r = style.dotRadiusPx;
    return {anchor.x - r, anchor.y - r, 2 * r + 1, 2 * r + 1};
}

std::vector<PlaceLabel> placeLabels(const localize::SiteDescription& site, const CampProjection& px,
                                    const LabelStyle& style, cv::Size canvas) {
    // A handful of fixed candidate positions tried in order: a greedy
    // placement is enough for a few dozen labels, and keeps the usual
    // position wherever it is free (no label moves without a reason).
    const cv::Rect inside(cv::Point(0, 0), canvas);
    // Every other place's dot is in the way too: a label over another
    // place's dot reads as that place's. (The usual label may touch its own;
    // a moved one may not.)
    std::vector<std::pair<int, cv::Rect>> dots;
    for (const localize::Place& p : site.places()) {
        if (const auto centre = placeCentre(p)) {
            dots.emplace_back(p.id, centreDot(px(centre->x(), centre->y()), style));
        }
    }
    std::vector<PlaceLabel> placed;
    for (const localize::Place& p : site.places()) {
        const auto centre = placeCentre(p);
        if (!centre) {
            continue;
        }
        PlaceLabel label;
        label.placeId = p.id;
        label.anchor = px(centre->x(), centre->y());
        label.texts = usualLabel(p, label.anchor, style);
        const cv::Rect usual = labelBox(label.texts);
        // The usual box mirrored to the other side of the centre; a label
        // centred on it is instead moved by half its width and more.
        const int mirror = 2 * (label.anchor.x - (usual.x + usual.width / 2));
        std::vector<int> dxs{0, mirror, mirror / 2};  // beside, other side, centred
        if (std::abs(mirror) < usual.width / 2) {
            dxs = {0, usual.width / 2 + 6, -(usual.width / 2 + 6)};
        }
        std::vector<cv::Point> shifts;
        for (const int k : {0, -1, 1, -2, 2, -3, 3}) {
            for (const int dx : dxs) {
                shifts.emplace_back(dx, k * (usual.height + 1));
            }
        }
        cv::Point best = shifts.front();
        double bestCost = std::numeric_limits<double>::infinity();
        for (const cv::Point& d : shifts) {
            const cv::Rect box = usual + d;
            double cost = 0.0;
            for (const PlaceLabel& q : placed) {
                cost += (box & q.box).area();
            }
            for (const auto& [id, dot] : dots) {
                cost += id == p.id && d == cv::Point(0, 0) ? 0 : (box & dot).area();
            }
            cost += box.area() - (box & inside).area();  // outside the image
            if (cost < bestCost) {
                bestCost = cost;
                best = d;
            }
            if (cost == 0.0) {
                break;
            }
        }
        for (LabelText& t : label.texts) {
            t.origin += best;
        }
        label.box = usual + best;
        label.moved = best != cv::Point(0, 0);
        placed.push_back(std::move(label));
    }
    return placed;
}

std::vector<PlaceLabel> drawPlaceLabels(cv::Mat& img, const localize::SiteDescription& site,
                                        const CampProjection& px, const LabelStyle& style) {
    const std::vector<PlaceLabel> labels = placeLabels(site, px, style, img.size());
    for (const PlaceLabel& label : labels) {
        const localize::Place& p = site.places()[*site.indexOfId(label.placeId)];
        cv::circle(img, label.anchor, style.dotRadiusPx, style.dot, cv::FILLED,
                   style.dotAntialiased ? cv::LINE_AA : cv::LINE_8);
        const cv::Scalar ink =
            style.restrictedInk && isRestricted(p) ? *style.restrictedInk : style.ink;
        for (const LabelText& t : label.texts) {
            cv::putText(img, t.text, t.origin, t.font, t.scale, ink, 1, cv::LINE_AA);
        }
        if (label.moved) {
            // A leader from the dot to the nearest point of the moved label.
            const cv::Rect& b = label.box;
            const cv::Point near(std::clamp(label.anchor.x, b.x, b.x + b.width - 1),
                                 std::clamp(label.anchor.y, b.y, b.y + b.height - 1));
            cv::line(img, label.anchor, near, ink, 1, cv::LINE_AA);
        }
    }
    return labels;
}

void drawScaleBar(cv::Mat& img, double pxPerM, double lengthM) {
    const int y0 = img.rows - 16;
    const int barPx = static_cast<int>(lengthM * pxPerM);
    cv::line(img, cv::Point(12, y0), cv::Point(12 + barPx, y0), cv::Scalar(0, 0, 0), 3);
    cv::putText(img, fmt::format("{:g} m", lengthM), cv::Point(18 + barPx, y0 + 5),
                cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void drawScaleText(cv::Mat& img, double pxPerM) {
    cv::putText(img, fmt::format("scale: 10 m = {:.0f} px", 10 * pxPerM),
                cv::Point(10, img.rows - 12), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60),
                1, cv::LINE_AA);
}

}  // namespace camploc::tools
