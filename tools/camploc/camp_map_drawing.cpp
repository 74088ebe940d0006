#include "camp_map_drawing.h"

#include <cmath>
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

void drawPlaceLabels(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
                     const LabelStyle& style) {
    for (const localize::Place& p : site.places()) {
        const auto centre = placeCentre(p);
        if (!centre) {
            continue;
        }
        const cv::Point c = px(centre->x(), centre->y());
        cv::circle(img, c, style.dotRadiusPx, style.dot, cv::FILLED,
                   style.dotAntialiased ? cv::LINE_AA : cv::LINE_8);
        const cv::Scalar ink =
            style.restrictedInk && isRestricted(p) ? *style.restrictedInk : style.ink;
        if (style.oneLine) {
            cv::putText(img, fmt::format("{} {}", p.id, p.name), c + cv::Point(5, -5),
                        cv::FONT_HERSHEY_SIMPLEX, 0.33, ink, 1, cv::LINE_AA);
        } else {
            cv::putText(img, std::to_string(p.id), c + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                        0.45, ink, 1, cv::LINE_AA);
            cv::putText(img, p.name, c + cv::Point(-static_cast<int>(p.name.size()) * 3, 14),
                        cv::FONT_HERSHEY_PLAIN, 0.8, ink, 1, cv::LINE_AA);
        }
    }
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
